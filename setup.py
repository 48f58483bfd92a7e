"""The C twins of the single-item paths (``orientation._single``).

Optional: where no C compiler is found the package installs without them and single
items take the plain-Python path (the same results, about a microsecond slower a call).
"""

import numpy
from setuptools import Extension, setup

setup(
    ext_modules=[
        Extension(
            "orientation._single",
            ["src/orientation/_single.c"],
            include_dirs=[numpy.get_include()],
            define_macros=[("NPY_NO_DEPRECATED_API", "NPY_1_7_API_VERSION")],
            # IEEE arithmetic exactly as written: the results must be the Python path's bits
            extra_compile_args=["-O2", "-ffp-contract=off", "-fno-fast-math"],
            optional=True,
        )
    ]
)
