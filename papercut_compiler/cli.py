"""The `papercut` command: arguments -> pipeline calls -> printed errors. No logic of its own.

Exit status: 0 success, 1 an invalid design, 2 scene errors, 3 an internal error (a bug).
"""

from __future__ import annotations

import argparse
import glob
import sys
from pathlib import Path

EXIT_OK, EXIT_INVALID, EXIT_SCENE, EXIT_BUG = 0, 1, 2, 3


def scene_files(args: list[str]) -> list[tuple[Path, Path]]:
    """(scene file, output subfolder) for files, folders (every *.yaml below, sorted; outputs
    mirror the subfolders) and globs, each scene once."""
    found: list[tuple[Path, Path]] = []
    for arg in args:
        p = Path(arg)
        if p.is_dir():
            found.extend((q, q.parent.relative_to(p)) for q in sorted(p.rglob("*.yaml")) if q.is_file())
        elif any(c in arg for c in "*?["):
            matches = sorted(glob.glob(arg, recursive=True))
            found.extend((Path(m), Path()) for m in matches if m.endswith((".yaml", ".yml")))
        else:
            found.append((p, Path()))
    seen: set[Path] = set()
    return [(p, sub) for p, sub in found if not (p in seen or seen.add(p))]


def _source_lines(path: str, cache: dict) -> list[str] | None:
    if path not in cache:
        try:
            cache[path] = Path(path).read_text(encoding="utf-8").splitlines()
        except (OSError, UnicodeDecodeError):
            cache[path] = None
    return cache[path]


def print_diagnostics(exc, stream=None) -> None:
    """Each diagnostic with its source line and caret, then a count of errors and warnings."""
    stream = stream or sys.stderr
    diagnostics = exc if isinstance(exc, list) else exc.diagnostics
    cache: dict = {}
    for d in diagnostics:
        print(d.format(_source_lines(d.position.path, cache)), file=stream)
    counts = []
    for severity in ("error", "warning"):
        n = sum(d.severity == severity for d in diagnostics)
        if n:
            counts.append(f"{n} {severity}{'s' if n != 1 else ''}")
    print(", ".join(counts), file=stream)


def _run(fn, *args):
    """Call `fn`; map user errors to their exit codes, and say plainly that anything else is a bug."""
    from .errors import PapercutError

    try:
        return fn(*args), EXIT_OK
    except PapercutError as exc:
        print_diagnostics(exc)
        return None, exc.exit_code
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return None, 130
    except Exception:
        import traceback

        traceback.print_exc()
        print(
            "papercut: internal error (this is a bug in papercut_compiler; please report it)",
            file=sys.stderr,
        )
        return None, EXIT_BUG


def cmd_build(ns: argparse.Namespace) -> int:
    from .pipeline import compile_scene, write_outputs

    files = scene_files(ns.scenes)
    if not files:
        print("papercut: no scene files found", file=sys.stderr)
        return EXIT_SCENE
    worst = EXIT_OK
    for path, sub in files:
        build, code = _run(compile_scene, path, ns.allow_dir, None, ns.format or None)
        if build is not None and build.warnings:
            print_diagnostics(build.warnings)
        if build is not None:
            out = Path(ns.out) / sub
            written, code = _run(write_outputs, out, build.files)
            if written is not None and not ns.quiet:
                holes = len(build.region.polygon.interiors)
                names = ", ".join(p.name for p in written)
                print(f"{path}: {holes} holes, cut {build.plan.cut_length / 1000:.2f} m -> {out}/ {names}")
        worst = max(worst, code)
    return worst


def cmd_check(ns: argparse.Namespace) -> int:
    from .pipeline import check_manufacturable, check_scene, evaluate_scene

    files = scene_files(ns.scenes)
    if not files:
        print("papercut: no scene files found", file=sys.stderr)
        return EXIT_SCENE
    worst = EXIT_OK
    for path, _ in files:
        result, code = _run(check_scene, path)
        if result is not None and ns.design:
            evaluated, code = _run(evaluate_scene, *result, ns.allow_dir)
            if evaluated is not None:
                made, code = _run(check_manufacturable, result[0], *evaluated[:2])
                if made is not None and made[1]:
                    print_diagnostics(made[1])
        if code == EXIT_OK and not ns.quiet:
            print(f"{path}: ok")
        worst = max(worst, code)
    return worst


def cmd_schema(ns: argparse.Namespace) -> int:
    import json

    from .schema.scene import json_schema

    text = json.dumps(json_schema(), indent=2, ensure_ascii=False) + "\n"
    if ns.output in (None, "-"):
        sys.stdout.write(text)
    else:
        from .pipeline import write_outputs

        out = Path(ns.output)
        write_outputs(out.parent if str(out.parent) else ".", {out.name: text.encode("utf-8")})
    return EXIT_OK


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="papercut", description="Compile paper-cut scenes to cut files."
    )
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")

    b = sub.add_parser("build", help="compile scenes to PDF, HPGL, SVG and a report")
    b.add_argument("scenes", nargs="+", help="scene files, folders or globs")
    b.add_argument("-o", "--out", default="build", help="output folder (default: build)")
    b.add_argument("--format", action="append", help="write only this format (repeatable)")
    b.add_argument(
        "--allow-dir",
        action="append",
        default=[],
        help="also allow reading files below this folder",
    )
    b.add_argument("-q", "--quiet", action="store_true")
    b.set_defaults(func=cmd_build)

    c = sub.add_parser("check", help="validate scenes without writing anything")
    c.add_argument("scenes", nargs="+")
    c.add_argument(
        "--design", action="store_true", help="also evaluate the design and check it is one piece"
    )
    c.add_argument("--allow-dir", action="append", default=[])
    c.add_argument("-q", "--quiet", action="store_true")
    c.set_defaults(func=cmd_check)

    s = sub.add_parser("schema", help="print or write the JSON Schema of the scene language")
    s.add_argument("-o", "--output", help="file to write (default: standard output)")
    s.set_defaults(func=cmd_schema)

    try:
        from .send_cli import add_arguments
    except ImportError:
        pass
    else:
        add_arguments(sub)
    return p


def main(argv: list[str] | None = None) -> int:
    ns = parser().parse_args(argv)
    if "func" not in ns:
        parser().print_help()
        return EXIT_SCENE
    code = ns.func(ns)
    sys.stdout.flush()
    return code


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
