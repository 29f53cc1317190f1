"""papercut_compiler: a declarative compiler for paper-cut designs.

    from papercut_compiler import compile_scene
    build = compile_scene("scenes/operators.yaml")   # the checked Region, its plan, output bytes

Implements Xu, Kaplan and Mi, "Computer-Generated Papercutting": image and pattern leaves,
and the paper's connectivity-preserving operators, checked at every step.
"""

from __future__ import annotations

__version__ = "0.6.0"

__all__ = [
    "compile_scene",
    "load_scene",
    "check_scene",
    "write_outputs",
    "Region",
    "Pattern",
    "Pieces",
]


def __getattr__(name: str):
    # lazy, so that `import papercut_compiler` stays cheap for the editor loop
    if name in ("compile_scene", "load_scene", "check_scene", "write_outputs"):
        from . import pipeline

        return getattr(pipeline, name)
    if name in ("Region", "Pattern", "Pieces"):
        from . import regions

        return getattr(regions, name)
    raise AttributeError(name)
