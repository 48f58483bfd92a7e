"""The C twins of the single-item paths (``orientation._single``).

Optional: where no C compiler (or no numpy to build against) is found the package
installs without them and single items take the plain-Python path (the same results,
about a microsecond slower a call).
"""

import os
import subprocess
import sys

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext


class BuildExt(build_ext):
    """Finds numpy's headers when building, so that reading this file needs no numpy; then
    compiles the loop kernels of ``orientation._kernels.aot`` ahead of time beside the C
    twins (optional too: without them the kernels are compiled by numba at run time)."""

    def finalize_options(self) -> None:
        super().finalize_options()
        try:
            import numpy
        except ImportError:
            return  # the compile fails for want of numpy's headers, and is optional
        for extension in self.extensions:
            extension.include_dirs.append(numpy.get_include())

    def run(self) -> None:
        super().run()
        target = os.path.dirname(os.path.abspath(self.get_ext_fullpath("orientation._single")))
        source = os.path.join(os.path.dirname(os.path.abspath(__file__)), "src")
        # the sources first on the path from within (a build environment's sitecustomize may
        # drop PYTHONPATH entries that an editable install's .pth also names)
        code = f"import sys; sys.path.insert(0, {source!r}); from orientation._kernels.aot import build; print(build({target!r}))"
        done = subprocess.run([sys.executable, "-c", code], check=False)
        if done.returncode != 0:
            print("warning: the ahead-of-time loop kernels were not built; numba compiles them at run time",
                  file=sys.stderr)


setup(
    cmdclass={"build_ext": BuildExt},
    ext_modules=[
        Extension(
            "orientation._single",
            ["src/orientation/_single.c"],
            define_macros=[("NPY_NO_DEPRECATED_API", "NPY_1_7_API_VERSION")],
            libraries=["m"],
            # IEEE arithmetic exactly as written, and sin and cos as libm's calls (glibc's
            # sincos where the code asks for it, which gives their bits): the results must
            # be the bits of the Python path (CPython's math module).
            # No errno from sqrt lets it be the instruction alone (the same bits). -O3 measured
            # no faster (the loops do not vectorise either way), and GCC 12's vectoriser fuses
            # a * b +- c into fmaddsub despite -ffp-contract=off.
            extra_compile_args=["-O2", "-fno-math-errno", "-ffp-contract=off", "-fno-fast-math", "-fno-builtin-sin", "-fno-builtin-cos"],
            optional=True,
        )
    ],
)
