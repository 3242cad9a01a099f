"""`pip install --no-build-isolation .`: builds the clump2d Python module with CMake and installs it
(docs/python.md, "Install").

Debian's packages give setuptools, pybind11 and numpy, but not scikit-build-core, so setuptools
drives CMake itself: the extension is the CMake target clump2d_py, built in the project's build
directory (build/, as scripts/setup.sh configures it; configured here when absent; another one
with CLUMP2D_CMAKE_BUILD_DIR). The data the module reads (cases/, validation/: the shape library
among them) go to <prefix>/share/clump2d, where the module finds them relative to itself
(standalone/core/data_dir.cpp), so the installed module works with the source tree gone.
"""
import os
import pathlib
import re
import shutil
import subprocess
import sys

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = pathlib.Path(__file__).resolve().parent
VERSION = re.search(r"project\(clump2d VERSION ([0-9.]+)", (ROOT / "CMakeLists.txt").read_text()).group(1)


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        if sys.version_info[:2] != (3, 11):
            sys.exit("clump2d: the module is built for Python 3.11 (YADE's /usr/bin/python3.11); this is %d.%d"
                     % sys.version_info[:2])
        build = pathlib.Path(os.environ.get("CLUMP2D_CMAKE_BUILD_DIR", ROOT / "build"))
        if not (build / "CMakeCache.txt").exists():
            subprocess.check_call(["cmake", "-S", str(ROOT), "-B", str(build), "-DCMAKE_BUILD_TYPE=Release"])
        jobs = str(os.cpu_count() or 2)
        subprocess.check_call(["cmake", "--build", str(build), "--target", "clump2d_py", "-j", jobs])
        built = sorted((build / "python").glob("clump2d*.so"))
        if not built:
            sys.exit("clump2d: cmake built no module in %s (is pybind11-dev installed?)" % (build / "python"))
        target = pathlib.Path(self.get_ext_fullpath(ext.name))
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(built[0], target)


def data_files():
    """cases/ and validation/ under share/clump2d, as `cmake --install` puts them."""
    out = {}
    for top in ("cases", "validation"):
        for path in sorted((ROOT / top).rglob("*")):
            rel = path.relative_to(ROOT)
            if path.is_file() and not {"__pycache__", ".snakemake"} & set(rel.parts):
                out.setdefault(str(pathlib.Path("share/clump2d") / rel.parent), []).append(str(rel))
    return sorted(out.items())


setup(
    name="clump2d",
    version=VERSION,
    description="2-D DEM of clumps of circular elements, with YADE and LIGGGHTS cross-checks",
    license="MIT",
    python_requires="==3.11.*",
    install_requires=["numpy"],
    ext_modules=[Extension("clump2d", sources=[])],
    cmdclass={"build_ext": CMakeBuild},
    data_files=data_files(),
    # setuptools' own build files under build/pip, beside CMake's tree in build/
    options={"build": {"build_base": "build/pip"}, "egg_info": {"egg_base": "build/pip"}},
    zip_safe=False,
)
