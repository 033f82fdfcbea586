"""Builds the planemap Python package with CMake (see pyproject.toml).

Environment:
  PLANEMAP_BUILD_DIR  reuse (and update) this CMake build tree instead of a fresh one under build/
  CMAKE_BUILD_PARALLEL_LEVEL  compile jobs (default 2)
"""

import os
import pathlib
import shutil
import subprocess
import sys

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = pathlib.Path(__file__).resolve().parent


class CMakeExtension(Extension):
    def __init__(self, name):
        super().__init__(name, sources=[])


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        target = pathlib.Path(self.get_ext_fullpath(ext.name)).resolve()
        build = pathlib.Path(os.environ.get("PLANEMAP_BUILD_DIR", ROOT / "build" / "python-wheel")).resolve()
        subprocess.run(["cmake", "-S", str(ROOT), "-B", str(build), "-DCMAKE_BUILD_TYPE=Release",
                        "-DPLANEMAP_BUILD_PYTHON=ON", f"-DPython3_EXECUTABLE={sys.executable}"], check=True)
        jobs = os.environ.get("CMAKE_BUILD_PARALLEL_LEVEL", "2")
        subprocess.run(["cmake", "--build", str(build), "--target", "_planemap", "-j", jobs], check=True)
        built = next((build / "python" / "planemap").glob("_planemap*" + target.suffix))
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(built, target)


setup(
    packages=["planemap"],
    package_dir={"planemap": "python/planemap"},
    ext_modules=[CMakeExtension("planemap._planemap")],
    cmdclass={"build_ext": CMakeBuild},
    zip_safe=False,
)
