"""Builds the extension scanfit._scanfit with the project's CMake build (only the library and the
module: no tests, benchmarks or program) and installs it beside the package's Python files."""

import os
import pathlib
import re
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
        build = pathlib.Path(self.build_temp).resolve() / "cmake"
        configure = [
            "cmake", "-S", str(ROOT), "-B", str(build), "-DCMAKE_BUILD_TYPE=Release",
            # The interpreter running pip is the one the module is for.
            f"-DPython3_EXECUTABLE={sys.executable}", "-DSCANFIT_PYTHON=ON",
            "-DSCANFIT_BUILD_TESTS=OFF", "-DSCANFIT_BUILD_BENCH=OFF",
        ]
        # The viewer's page is bundled from node_modules (scripts/install-deps runs npm ci); without
        # them the module is built without scanfit.view() rather than not at all.
        if not (ROOT / "node_modules" / "three" / "package.json").exists():
            print("scanfit: no node_modules (run scripts/install-deps for them): building without the viewer")
            configure.append("-DSCANFIT_VIEWER=OFF")
        subprocess.check_call(configure)
        jobs = os.environ.get("SCANFIT_JOBS", "2")
        subprocess.check_call(["cmake", "--build", str(build), "-j", jobs, "--target", "scanfit_python"])
        (module,) = (build / "python" / "scanfit").glob("_scanfit*.so")
        target = pathlib.Path(self.get_ext_fullpath(ext.name))
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(module, target)


def version():
    text = (ROOT / "CMakeLists.txt").read_text()
    return re.search(r"project\(scanfit VERSION ([0-9.]+)", text).group(1)


setup(
    version=version(),
    packages=["scanfit"],
    package_dir={"scanfit": "python/scanfit"},
    ext_modules=[CMakeExtension("scanfit._scanfit")],
    cmdclass={"build_ext": CMakeBuild},
    # Not build/: that is the Makefile's CMake build.
    options={"build": {"build_base": "build-pip"}, "egg_info": {"egg_base": "build-pip"}},
)
