"""The one compiled part: the connectivity kernel (papercut_compiler/image/_greedy.c).

Everything else is declared in pyproject.toml. The kernel is plain C against the CPython
buffer protocol; floating-point contraction is off so that every machine gives the same bytes.
If it cannot be built (no C compiler), the package still installs and the image leaves fall
back to the paper's own strategy, saying so.
"""

import sys

from setuptools import Extension, setup

flags = [] if sys.platform == "win32" else ["-O2", "-ffp-contract=off", "-std=c99"]

setup(
    ext_modules=[
        Extension(
            "papercut_compiler.image._greedy",
            ["papercut_compiler/image/_greedy.c"],
            extra_compile_args=flags,
            optional=True,
        )
    ]
)
