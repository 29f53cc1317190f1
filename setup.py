"""The compiled parts: the connectivity kernel (papercut_compiler/image/_greedy.c) and the curve
fit's (papercut_compiler/_curvefit.c).

Everything else is declared in pyproject.toml. The kernels are plain C against the CPython
buffer protocol; floating-point contraction is off so that every machine gives the same bytes.
If they cannot be built (no C compiler), the package still installs: the image leaves fall
back to the paper's own strategy, saying so, and the curve fit to numpy (the same bytes).
"""

import compileall
import sys
from pathlib import Path

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext


class BuildExtAndBytecode(build_ext):
    """build_ext that, in an editable install, also compiles the package's modules to bytecode
    in place, as pip does for the files of a regular install. Without it, where
    PYTHONDONTWRITEBYTECODE is set (many container images), every `papercut` process compiled
    each module it imports from source: 0.2 to 0.3 s of CPU per build on this machine."""

    def run(self) -> None:
        super().run()
        if getattr(self, "editable_mode", False) or self.inplace:
            package = Path(__file__).resolve().parent / "papercut_compiler"
            compileall.compile_dir(str(package), quiet=1)

flags = [] if sys.platform == "win32" else ["-O2", "-ffp-contract=off", "-std=c99"]
fast = [] if sys.platform == "win32" else ["-O3", "-ffp-contract=off", "-std=c99"]

setup(
    cmdclass={"build_ext": BuildExtAndBytecode},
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
