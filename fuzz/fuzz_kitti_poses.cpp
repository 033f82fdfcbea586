// libFuzzer target: read_kitti_poses. It reads a path (std::ifstream), so each input is written to
// one temporary file per process first (in $TMPDIR, else /tmp), removed at exit.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "fuzz_common.hpp"
#include "planemap/poses.hpp"

namespace {

struct TempFile {
  std::filesystem::path path;
  TempFile() {
    const char* dir = std::getenv("TMPDIR");
    path = std::filesystem::path(dir && *dir ? dir : "/tmp") /
           ("planemap_fuzz_poses_" + std::to_string(::getpid()) + ".txt");
  }
  ~TempFile() {
    std::error_code ec;
    std::filesystem::remove(path, ec);
  }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static TempFile file;
  {
    std::ofstream out(file.path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
    if (!out) {
      std::fprintf(stderr, "fuzz: cannot write %s\n", file.path.c_str());
      std::abort();
    }
  }
  planemap::fuzz::run_one([&] {
    for (const auto& pose : planemap::read_kitti_poses(file.path)) {
      planemap::fuzz::require(pose.matrix().allFinite(), "read_kitti_poses returned a non-finite pose");
    }
  });
  return 0;
}
