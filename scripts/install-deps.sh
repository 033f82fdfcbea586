#!/usr/bin/env bash
# Installs everything planemap needs from Debian 12 packages. Idempotent; works as root or with sudo.
#   bash scripts/install-deps.sh            # build + test + peers used by reference tests/benchmarks
#   bash scripts/install-deps.sh --minimal  # only what the library and CLI need to build
set -euo pipefail

minimal=0
[[ "${1:-}" == "--minimal" ]] && minimal=1

build_packages=(
  build-essential cmake pkg-config git
  libeigen3-dev liblzf-dev nlohmann-json3-dev libyaml-cpp-dev libpng-dev libcli11-dev
  libcgal-dev libgmp-dev libmpfr-dev libnanoflann-dev liboctomap-dev libtbb-dev
  libcpp-httplib-dev  # planemap view's loopback server
)
# The viewer page is bundled from viewer/ (three.js, esbuild) by node at build time. A node that is
# already installed (e.g. from another repository, with its own npm) is used as it is.
command -v node >/dev/null || build_packages+=(nodejs)
command -v npm >/dev/null || build_packages+=(npm)
test_packages=(
  libgtest-dev libgmock-dev libbenchmark-dev
  python3 python3-numpy python3-dev pybind11-dev python3-pytest python3-matplotlib
  python3-pip python3-setuptools python3-wheel python3-venv  # pip install --no-build-isolation . (README)
  clang-14 libclang-rt-14-dev  # the fuzz preset: libFuzzer + sanitizer runtimes (docs/HARDENING.md)
  # Peers: reference files and comparisons in tests and benchmarks only, never in the core library.
  # libpcl-dev: the PCL planar-regions peer in bench/ (normals + RegionGrowing + ConvexHull).
  pcl-tools libpcl-dev python3-open3d
  chromium  # the viewer's browser test (playwright-core drives /usr/bin/chromium)
)

packages=("${build_packages[@]}")
((minimal)) || packages+=("${test_packages[@]}")

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
# viewer/node_modules from the npm registry, exactly as package-lock.json says (skipped when done).
install_viewer_modules() {
  local viewer
  viewer="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)/viewer"
  if [[ -f "$viewer/node_modules/.package-lock.json" && "$viewer/node_modules/.package-lock.json" -nt "$viewer/package-lock.json" ]]; then
    echo "install-deps: viewer/node_modules up to date"
    return
  fi
  echo "install-deps: npm ci in viewer/"
  (cd "$viewer" && npm ci --no-audit --no-fund --loglevel=error)
}

if ((${#missing[@]} == 0)); then
  echo "install-deps: all ${#packages[@]} packages already installed"
  install_viewer_modules
  exit 0
fi

as_root=()
if [[ $(id -u) -ne 0 ]]; then
  command -v sudo >/dev/null || { echo "install-deps: need root or sudo to install: ${missing[*]}" >&2; exit 1; }
  as_root=(sudo)
fi
echo "install-deps: installing ${#missing[@]} packages: ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
"${as_root[@]}" apt-get update -qq
"${as_root[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
install_viewer_modules
echo "install-deps: done"
