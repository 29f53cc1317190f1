"""The compiled parts: the connectivity kernel (papercut_compiler/image/_greedy.c) and the curve
fit's (papercut_compiler/_curvefit.c).

Everything else is declared in pyproject.toml. The kernels are plain C against the CPython
buffer protocol; floating-point contraction is off so that every machine gives the same bytes.
If they cannot be built (no C compiler), the package still installs: the image leaves fall
back to the paper's own strategy, saying so, and the curve fit to numpy (the same bytes).
"""

import sys

from setuptools import Extension, setup

flags = [] if sys.platform == "win32" else ["-O2", "-ffp-contract=off", "-std=c99"]
fast = [] if sys.platform == "win32" else ["-O3", "-ffp-contract=off", "-std=c99"]

setup(
    ext_modules=[
        Extension(
            "papercut_compiler.image._greedy",
            ["papercut_compiler/image/_greedy.c"],
            extra_compile_args=flags,
            optional=True,
        ),
        Extension(
            "papercut_compiler._curvefit",
            ["papercut_compiler/_curvefit.c"],
            extra_compile_args=fast,
            optional=True,
        ),
    ]
)
