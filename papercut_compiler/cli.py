"""The `papercut` command: arguments -> pipeline calls -> printed errors. No logic of its own.

Exit status: 0 success, 1 an invalid design, 2 scene errors, 3 an internal error (a bug).
"""

from __future__ import annotations

import argparse
import glob
import os
import sys
from pathlib import Path
from typing import TYPE_CHECKING, NoReturn

if TYPE_CHECKING:
    from .shards import Split

EXIT_OK, EXIT_INVALID, EXIT_SCENE, EXIT_BUG = 0, 1, 2, 3
EXIT_PIPE = 141  # what a shell shows for a tool its output's reader left (128 + SIGPIPE)
MAX_SHOWN = 50  # diagnostics printed for one scene; a design that breaks badly can have thousands


def _default_jobs() -> int:
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1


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
    """The lines of a scene file, as its positions count them; None for a file that cannot be
    read, or one over the size limit (it was refused unread, and is not read here either)."""
    if path not in cache:
        from .context import Limits
        from .errors import split_lines

        try:
            p = Path(path)
            if p.stat().st_size > Limits().max_scene_bytes or not p.is_file():
                raise OSError("not shown")
            cache[path] = split_lines(p.read_text(encoding="utf-8"))
        except (OSError, UnicodeDecodeError, ValueError):
            cache[path] = None
    return cache[path]


def print_diagnostics(exc, stream=None, errors_only: bool = False) -> None:
    """Each diagnostic with its source line and caret, then a count of errors, warnings, notes.
    A diagnostic said twice (the same message at the same place) is printed once; with
    `errors_only` (`-q`), warnings and notes are not printed."""
    stream = stream or sys.stderr
    diagnostics = exc if isinstance(exc, list) else exc.diagnostics
    diagnostics = list(dict.fromkeys(diagnostics))
    if errors_only:
        diagnostics = [d for d in diagnostics if d.severity == "error"]
    cache: dict = {}
    for d in diagnostics[:MAX_SHOWN]:
        # the lines of a diagnostic are free of control characters (Diagnostic.format)
        print(d.format(_source_lines(d.position.path, cache)), file=stream)
    if len(diagnostics) > MAX_SHOWN:
        print(f"... and {len(diagnostics) - MAX_SHOWN} more (the report lists every one)", file=stream)
    counts = []
    for severity in ("error", "warning", "note"):
        n = sum(d.severity == severity for d in diagnostics)
        if n:
            counts.append(f"{n} {severity}{'s' if n != 1 else ''}")
    if counts:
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

        from .errors import escape_controls

        # the exception's message may quote the scene
        print(escape_controls(traceback.format_exc().rstrip("\n"), keep="\n"), file=sys.stderr)
        print(
            "papercut: internal error (this is a bug in papercut_compiler; please report it)",
            file=sys.stderr,
        )
        return None, EXIT_BUG


def _size(text: str) -> int:
    """A size in bytes from 512M, 2G, 100k or 4096 (argparse reports a bad one, exit 2)."""
    units = {"k": 1 << 10, "m": 1 << 20, "g": 1 << 30}
    t = text.strip().lower().rstrip("b")
    try:
        size = int(float(t[:-1]) * units[t[-1]]) if t and t[-1] in units else int(t)
    except ValueError:
        size = -1
    if size < 0:
        raise argparse.ArgumentTypeError(f"'{text}' is not a size: write e.g. 512M, 2G, 100k or bytes")
    return size


FORMAT_ALIASES = {"plt": "hpgl", "hpg": "hpgl"}
"""File suffixes people type for a format."""


def _formats(values: list[str] | None) -> tuple[str, ...] | None:
    """The `--format` values checked against the emitters; SystemExit(2) with a suggestion."""
    if not values:
        return None
    from .errors import did_you_mean, quote
    from .layers.model import STACK_OUTPUTS
    from .registry import EMITTERS

    known = (*EMITTERS, *STACK_OUTPUTS)  # the stack's previews: written by layered scenes
    out = []
    for value in values:
        key = value.strip().lower().lstrip(".")
        name = FORMAT_ALIASES.get(key, key)
        if name in known:
            out.append(name)
            continue
        if name == "json":
            hint = " (the .json report is always written)"
        else:
            hint = did_you_mean(name, known)
        print(
            f"papercut: --format: unknown format {quote(value)}{hint}; one of: {', '.join(known)}",
            file=sys.stderr,
        )
        raise SystemExit(EXIT_SCENE)
    return tuple(dict.fromkeys(out))


def _usage_error(flag: str, path: str, reason: str) -> NoReturn:
    from .errors import escape_controls

    print(escape_controls(f"papercut: {flag} {path}: {reason}"), file=sys.stderr)
    raise SystemExit(EXIT_SCENE)


def _output_folder(path: str, flag: str = "-o") -> Path:
    """An output folder that is not a file and can be made and written; SystemExit(2) with
    the reason otherwise, before anything is built."""
    out = Path(path)
    reason = _unusable_folder(out)
    if reason:
        _usage_error(flag, path, reason)
    return out


def _version() -> str:
    from . import __version__

    return __version__


def _output_file(path: str, flag: str) -> str:
    """An output file whose folder can be made and written (see _output_folder)."""
    target = Path(path)
    reason = "this is a folder; give a file name" if target.is_dir() else None
    reason = reason or _unusable_folder(target.parent, below=True)
    if reason:
        _usage_error(flag, path, reason)
    return path


def _unusable_folder(out: Path, below: bool = False) -> str | None:
    """Why `out` cannot be (made into) a folder for outputs, or None: it is a file, a symbolic
    link to nothing, below a file, or in a folder this user cannot write (tried, not guessed
    from permission bits: root ignores those, and /proc refuses everyone)."""
    where = f"its folder {out}" if below else "it"
    try:
        if out.is_symlink() and not out.exists():
            return f"{where} is a symbolic link to a missing path"
        if out.exists():
            if not out.is_dir():
                return (
                    f"{where} is a file" if below else "this is a file; give a folder for the outputs"
                )
            return _cannot_write(out)
        for parent in out.parents:
            if parent.is_symlink() and not parent.exists():
                return f"{parent} is a symbolic link to a missing path"
            if parent.exists():
                if not parent.is_dir():
                    return f"{parent} is a file, so no folder can be made below it"
                if ".." in out.relative_to(parent).parts:
                    return f"'..' follows a folder that does not exist below {parent}"
                return _cannot_write(parent)
    except (OSError, ValueError) as exc:  # a name too long, a NUL byte
        return getattr(exc, "strerror", None) or str(exc)
    return None


def _cannot_write(folder: Path) -> str | None:
    import tempfile

    try:
        os.rmdir(tempfile.mkdtemp(prefix=".papercut-", dir=folder))
    except OSError as exc:
        return f"cannot create anything in {folder} ({exc.strerror or exc})"
    return None


def _default_cache() -> str:
    return os.environ.get("PAPERCUT_CACHE") or _default_local()


def _default_local() -> str:
    """The local folder of the node cache: $PAPERCUT_CACHE_LOCAL or the user's cache folder."""
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return os.environ.get("PAPERCUT_CACHE_LOCAL") or os.path.join(base, "papercut_compiler")


def _cache_setup(ns: argparse.Namespace):
    """(local folder, remote store or None) that the cache options name; None without a
    cache. A URL that cannot be used is one line and exit 2, before anything is built."""
    if ns.no_cache:
        return None
    import uuid

    from .cache import CacheUrlError, parse_cache

    try:
        return parse_cache(
            ns.cache,
            getattr(ns, "cache_local", None) or _default_local(),
            getattr(ns, "cache_mode", None),
            getattr(ns, "cache_timeout", 5.0),
            uuid.uuid4().hex,  # this run: its worker processes share "the remote is down"
        )
    except CacheUrlError as exc:
        print(f"papercut: {exc}", file=sys.stderr)
        raise SystemExit(EXIT_SCENE) from None


def _open_cache(ns: argparse.Namespace, size: int | None = None):
    """The node cache the options name (a folder, or a folder in front of a shared store)."""
    setup = _cache_setup(ns)
    if setup is None:
        return None
    from .cache import DEFAULT_MAX_BYTES, open_cache

    return open_cache(setup[0], size or DEFAULT_MAX_BYTES, setup[1])


def _mute_output() -> None:
    """Point stdout and stderr at the null device once their reader has gone (a closed pipe),
    so that the build still finishes and updates its manifest instead of dying mid-way."""
    null = os.open(os.devnull, os.O_WRONLY)
    for stream in (sys.stdout, sys.stderr):
        try:
            os.dup2(null, stream.fileno())
        except (OSError, ValueError):
            pass
    os.close(null)


class _Progress:
    """One updating line on a terminal; a plain line per scene elsewhere (CI logs). Under
    `quiet` only errors and the scenes that failed or are stale are printed."""

    def __init__(self, quiet: bool, out: Path):
        self.tty = sys.stderr.isatty() and not quiet
        self.quiet = quiet
        self.out = out
        self.tally = _Tally()

    def __call__(self, r, done: int, total: int) -> None:
        self.tally.add(r)
        try:
            self._show(r, done, total)
        except BrokenPipeError:  # `papercut build ... | head`: the build goes on unheard
            _mute_output()

    def _show(self, r, done: int, total: int) -> None:
        from .errors import escape_controls

        shown = [d for d in r.diagnostics if d.severity == "error"] if self.quiet else r.diagnostics
        if shown or r.traceback:
            if self.tty:
                print("\r\033[K", end="", file=sys.stderr)
            print_diagnostics(shown)
        if r.traceback:  # its messages may quote the scene
            print(escape_controls(r.traceback.rstrip("\n"), keep="\n"), file=sys.stderr)
            print(escape_controls(f"papercut: internal error in {r.scene} (this is a bug in papercut_compiler; please report it)"), file=sys.stderr)
        if r.status == "built":
            line = f"{r.scene}: built -> {self.out / r.sub} ({', '.join(r.written)})"
        elif r.status == "stale":
            line = f"{r.scene}: out of date ({r.reason})"
        elif r.status == "failed":
            line = f"{r.scene}: failed"
        else:
            line = f"{r.scene}: up to date"
        line = escape_controls(line)  # names from the scene or the file system
        if self.tty:
            end = "\n" if done == total else ""
            print(f"\r\033[K[{done}/{total}] {line}", end=end, file=sys.stderr, flush=True)
        elif not self.quiet or r.status in ("failed", "stale"):
            print(f"[{done}/{total}] {line}")


class _Tally:
    """What a build did, for its one closing line: scenes by outcome, and what this run said
    by severity: each scene's diagnostics, the warnings its build printed itself (the missing
    connectivity kernel's), and the run's own (the remote cache's, added by cmd_build).

    A scene that is up to date is not built, so nothing is said about it: its notes and
    warnings are those of the build that made its outputs. The line says so rather than
    count them as none: `papercut: 30 up to date` or `...; 0 errors, 1 warning, 3 notes
    (the 28 up to date not rechecked)`."""

    ORDER = ("built", "up to date", "stale", "failed")

    def __init__(self) -> None:
        self.scenes: dict[str, int] = {}
        self.said: dict[str, int] = {}

    def add(self, r) -> None:
        self.scenes[r.status] = self.scenes.get(r.status, 0) + 1
        for d in dict.fromkeys(r.diagnostics):
            self.said[d.severity] = self.said.get(d.severity, 0) + 1
        if r.printed_warnings:
            self.said["warning"] = self.said.get("warning", 0) + r.printed_warnings

    def line(self) -> str:
        parts = [f"{self.scenes[s]} {'out of date' if s == 'stale' else s}" for s in self.ORDER if s in self.scenes]
        head = f"papercut: {', '.join(parts) or 'nothing to do'}"
        built = self.scenes.get("built", 0) + self.scenes.get("failed", 0)
        if not built and not any(self.said.values()):
            return head  # nothing was built, so nothing was said (see the class's docstring)
        said = [
            f"{self.said.get(k, 0)} {k}{'s' if self.said.get(k, 0) != 1 else ''}"
            for k in ("error", "warning", "note")
        ]
        fresh = self.scenes.get("up to date", 0)
        aside = f" (the {fresh} up to date not rechecked)" if fresh else ""
        return f"{head}; {', '.join(said)}{aside}"

    @property
    def troubled(self) -> bool:
        return bool(self.scenes.get("failed") or self.scenes.get("stale"))


def _warn_rules(text: str | None) -> tuple[str, ...]:
    """The rules `--warn` names (bridge, strip, hole, web, or all); SystemExit(2) otherwise."""
    if not text:
        return ()
    from .manufacture.settings import Material

    rules = tuple(r.strip() for r in text.split(",") if r.strip())
    try:
        Material().downgraded(rules)
    except ValueError as exc:
        print(f"papercut: --warn: {exc}", file=sys.stderr)
        raise SystemExit(EXIT_SCENE) from None
    return rules


def cmd_build(ns: argparse.Namespace) -> int:
    from .batch import BuildOptions, build_scenes

    files = scene_files(ns.scenes)
    if not files:
        print("papercut: no scene files found", file=sys.stderr)
        return EXIT_SCENE
    if ns.timings and not ns.shard:
        print("papercut: build: --timings needs --shard (it balances the shards)", file=sys.stderr)
        return EXIT_SCENE
    if ns.shard:
        try:
            i, n = (int(v) for v in ns.shard.split("/"))
            assert 1 <= i <= n
        except (ValueError, AssertionError):
            from .errors import quote

            print(f"papercut: --shard takes I/N with 1 <= I <= N, not {quote(ns.shard)}", file=sys.stderr)
            return EXIT_SCENE
        everything = files
        files, planned = _plan_shard(files, i, n, ns)
    if ns.catalogue and not ns.check:
        _output_file(ns.catalogue, "--catalogue")
    if ns.site and not ns.check:
        _output_folder(ns.site, "--site")
    cache = _cache_setup(ns)
    options = BuildOptions(
        out=_output_folder(ns.out),
        jobs=max(1, ns.jobs),
        cache_dir=None if cache is None else cache[0],
        cache_max=ns.cache_size,
        cache_remote=None if cache is None else cache[1],
        formats=_formats(ns.format),
        allow_dirs=tuple(ns.allow_dir),
        check=ns.check,
        force=ns.force,
        warn=_warn_rules(ns.warn),
    )
    progress = _Progress(ns.quiet, options.out)
    results, code = _run(build_scenes, files, options, progress)
    if results is None:
        return code
    if ns.shard and not ns.check:
        from .batch import write_shard_record

        write_shard_record(everything, i, planned, results, options)
    if not ns.check:
        _write_catalogue_and_site(ns, results, options.out)
    if cache is not None and cache[1] is not None:
        from .cache.remote import warnings_said

        progress.tally.said["warning"] = progress.tally.said.get("warning", 0) + warnings_said(cache[1], cache[0])
    if not ns.quiet or progress.tally.troubled:
        try:
            print(progress.tally.line(), flush=True)
        except BrokenPipeError:
            _mute_output()
    return max([r.code for r in results] + [EXIT_OK])


def _plan_shard(files: list, index: int, count: int, ns: argparse.Namespace) -> tuple[list, Split]:
    """This shard's scenes and the split of all of them, planned from the timing history
    (`--timings`, default the output folder's; none: a split by count)."""
    from .batch import in_shard, split_specs
    from .shards import TIMINGS, read_timings

    source = Path(ns.timings) if ns.timings else Path(ns.out) / TIMINGS
    planned = split_specs(files, count, read_timings(source))
    mine = in_shard(files, index, planned)
    if not ns.quiet and not ns.check:
        known = planned.known
        how = f"by the CPU times of {known} of {len(files)} scenes in {source.as_posix()}" if known else "by count (no timing history)"
        print(f"shard {index}/{count}: {len(mine)} of {len(files)} scenes, balanced {how}")
    return mine, planned


def _write_catalogue_and_site(ns: argparse.Namespace, results: list, out: Path) -> None:
    """The catalogue PDF (`--catalogue`) and the gallery (`--site`) of the built designs, their
    paths checked before the build."""
    if ns.catalogue:
        from .catalogue import entries_for, make_catalogue
        from .pipeline import write_outputs

        entries = entries_for(results, out)
        target = Path(ns.catalogue)
        write_outputs(target.parent, {target.name: make_catalogue(entries)})
        if not ns.quiet:
            print(f"catalogue: {len(entries)} design{'' if len(entries) == 1 else 's'} -> {target}")
    if ns.site:
        from .site import designs_for, write_site

        pages = write_site(designs_for(results, out), Path(ns.site))
        if not ns.quiet:
            print(f"site: {pages} design{'' if pages == 1 else 's'} -> {Path(ns.site) / 'index.html'}")


def cmd_catalogue(ns: argparse.Namespace) -> int:
    """Merge the output folders of a sharded build into one, as one machine builds it."""
    if ns.catalogue:
        _output_file(ns.catalogue, "--catalogue")
    if ns.site:
        _output_folder(ns.site, "--site")
    out = _output_folder(ns.out)
    code, bug = _run(_merge, ns, out)
    return bug if code is None else code


def _merge(ns: argparse.Namespace, out: Path) -> int:
    from .errors import escape_controls
    from .merge import MergeRefused, merge_shards, shard_folders

    folders = shard_folders(ns.shards)  # a folder named twice (A A, A ./A) is merged once
    try:
        results = merge_shards(folders, out)
    except MergeRefused as exc:
        for line in exc.problems:
            print(escape_controls(f"papercut: catalogue: {line}"), file=sys.stderr)
        return EXIT_SCENE
    if not ns.quiet:
        scenes = f"{len(results)} scene{'s' if len(results) != 1 else ''}"
        shards = f"{len(folders)} shard folder{'s' if len(folders) != 1 else ''}"
        print(escape_controls(f"catalogue: {scenes} from {shards} -> {out}"))
    _write_catalogue_and_site(ns, results, out)
    return EXIT_OK


def _check_cache(ns: argparse.Namespace):
    """The node cache `check --design` evaluates through, as a build's; None without one."""
    if not ns.design:
        return None
    return _open_cache(ns, ns.cache_size)


def _evaluate_or_draw_pieces(loaded, graph, allow_dirs, markup, notes=None):
    """evaluate_scene; when the design falls apart and `markup` is a path, its pieces are
    drawn there (each in its own colour, with the message) before the error goes on. `notes`
    gets the nodes' notes (the bridges placed)."""
    from .errors import DesignError
    from .pipeline import evaluate_scene

    try:
        return evaluate_scene(loaded, graph, allow_dirs, notes=notes)
    except DesignError as exc:
        if markup is not None:
            from .context import Sheet
            from .manufacture.markup import pieces_page
            from .pipeline import write_outputs

            s = loaded.scene.sheet
            pdf = pieces_page(exc.diagnostics, Sheet(s.width, s.height, s.margin), loaded.scene.name)
            if pdf is not None:
                target = Path(markup)
                write_outputs(target.parent, {target.name: pdf})
        raise


def cmd_check(ns: argparse.Namespace) -> int:
    from .pipeline import check_design, check_manufacturable, check_scene

    files = scene_files(ns.scenes)
    if not files:
        print("papercut: no scene files found", file=sys.stderr)
        return EXIT_SCENE
    if ns.markup and not ns.design:
        print("papercut: check: --markup needs --design (it draws the evaluated design)", file=sys.stderr)
        return EXIT_SCENE
    if ns.markup:
        _output_file(ns.markup, "--markup")
    worst = EXIT_OK
    cache = _check_cache(ns)
    for path, _ in files:
        result, code = _run(check_scene, path, None, tuple(ns.allow_dir))
        if result is not None and ns.markup and result[1].roots:  # a page or two per layer
            from .layers.markup import markup_layers

            said, code = _run(
                markup_layers, *result, tuple(ns.allow_dir), ns.markup, _warn_rules(ns.warn)
            )
            if said:
                print_diagnostics(said, errors_only=ns.quiet)
        elif result is not None and ns.design and not ns.markup:  # through the node cache
            checked, code = _run(
                check_design, *result, tuple(ns.allow_dir), None, cache, _warn_rules(ns.warn)
            )
            if checked is not None and checked.diagnostics:
                print_diagnostics(checked.diagnostics, errors_only=ns.quiet)
        elif result is not None and ns.design:
            notes: list = []
            evaluated, code = _run(
                _evaluate_or_draw_pieces, *result, ns.allow_dir, ns.markup, notes
            )
            if evaluated is not None:
                from .errors import Diagnostic

                said = [Diagnostic(result[0].positions.lookup(n), t, "note") for n, t, _ in notes]
                bridges = [d for _, _, d in notes if isinstance(d, dict) and "from_mm" in d]
                made, code = _run(
                    check_manufacturable, result[0], *evaluated[:2], None, ns.markup,
                    _warn_rules(ns.warn), bridges,
                )
                if made is not None and (said or made[1]):
                    print_diagnostics(said + made[1], errors_only=ns.quiet)
        if code == EXIT_OK and not ns.quiet:
            from .errors import escape_controls

            print(f"{escape_controls(str(path))}: ok")
        worst = max(worst, code)
    if cache is not None:
        cache.prune()
    return worst


def cmd_watch(ns: argparse.Namespace) -> int:
    from .watch import build_with_preview, watch

    cache = _open_cache(ns)

    def once(scene: Path, out: Path):
        code, read, diagnostics, line = build_with_preview(scene, out, cache, tuple(ns.allow_dir))
        if diagnostics:
            print_diagnostics(diagnostics)
        from .errors import escape_controls

        print(escape_controls(line), flush=True)
        sys.stderr.flush()
        return code, read

    return watch(Path(ns.scene), _output_folder(ns.out), once, ns.interval, ns.max_builds)


def cmd_preview(ns: argparse.Namespace) -> int:
    import webbrowser

    from .preview.server import Preview
    from .preview.snapshot import build_snapshot, internal_error, summary

    scene = Path(ns.scene)
    if not scene.is_file():
        print(f"papercut: preview: {ns.scene}: no such scene file", file=sys.stderr)
        return EXIT_SCENE
    cache = _open_cache(ns)

    def build():
        try:
            return build_snapshot(scene, ns.scene, cache, tuple(ns.allow_dir))
        except Exception as exc:  # a bug: said on the page and here, and the server goes on
            import traceback

            traceback.print_exc()
            return internal_error(scene, ns.scene, exc)

    def report(snap):
        if snap.diagnostics:
            print_diagnostics(snap.diagnostics)
        print(summary(snap, ns.scene), flush=True)
        sys.stderr.flush()

    try:
        preview = Preview(scene, ns.scene, build, report, ns.port, ns.interval)
    except OSError as exc:
        print(f"papercut: preview: cannot listen on 127.0.0.1:{ns.port}: {exc.strerror or exc}", file=sys.stderr)
        return EXIT_SCENE
    print(f"papercut preview: {preview.url} (Ctrl-C stops)", flush=True)
    if ns.open:  # the page says "building" until the first build is published
        webbrowser.open(preview.url)
    preview.start()
    preview.wait()
    return EXIT_OK


def cmd_lsp(ns: argparse.Namespace) -> int:
    from .lsp.server import serve

    setup = _cache_setup(ns)  # the editor's builds use the local folder of a shared cache
    return serve(None if setup is None else str(setup[0]), tuple(ns.allow_dir), ns.preview)


def cmd_schema(ns: argparse.Namespace) -> int:
    import json

    from .schema.scene import json_schema

    text = json.dumps(json_schema(), indent=2, ensure_ascii=False) + "\n"
    if ns.output in (None, "-"):
        sys.stdout.write(text)
    else:
        from .pipeline import write_outputs

        out = Path(_output_file(ns.output, "-o"))
        write_outputs(out.parent if str(out.parent) else ".", {out.name: text.encode("utf-8")})
    return EXIT_OK


def _cache_options(p: argparse.ArgumentParser, when: str = "") -> None:
    p.add_argument(
        "--cache",
        default=_default_cache(),
        metavar="URL",
        help=f"{when}node cache: a folder, s3://bucket/prefix (any S3-compatible store; endpoint and "
        "credentials from the environment or ~/.aws) or a read-only https:// mirror "
        "(default: $PAPERCUT_CACHE or ~/.cache/papercut_compiler)",
    )
    p.add_argument("--no-cache", action="store_true", help=f"{when}evaluate every node afresh")
    p.add_argument(
        "--cache-local",
        metavar="DIR",
        help="the local folder kept in front of a remote cache: entries are looked for there "
        "first and every remote hit is copied there (default: $PAPERCUT_CACHE_LOCAL or "
        "~/.cache/papercut_compiler)",
    )
    p.add_argument(
        "--cache-mode",
        choices=["read", "write", "readwrite"],
        help="use of a remote cache: read never writes to it (pull requests), write never reads "
        "it (default: readwrite; read for an https:// mirror)",
    )
    p.add_argument(
        "--cache-timeout",
        type=float,
        default=5.0,
        metavar="SECONDS",
        help="connect and read timeout of each remote cache request; a remote that fails is "
        "reported once and left out for the rest of the run (default 5)",
    )


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="papercut", description="Compile paper-cut scenes to cut files."
    )
    p.add_argument("--version", action="version", version=f"papercut {_version()}")
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")

    b = sub.add_parser("build", help="compile scenes to PDF, HPGL, SVG and a report")
    b.add_argument("scenes", nargs="+", help="scene files, folders or globs")
    b.add_argument("-o", "--out", default="build", help="output folder (default: build)")
    b.add_argument("--format", action="append", help="write only this format (repeatable): pdf, hpgl, svg, gpgl, dxf, png; and for a layered scene lightbox, glb, 3mf")
    b.add_argument(
        "--allow-dir",
        action="append",
        default=[],
        help="also allow reading files below this folder",
    )
    b.add_argument("-j", "--jobs", type=int, default=_default_jobs(), help="scenes built at once (default: the cores)")
    _cache_options(b)
    b.add_argument("--cache-size", default="512M", type=_size, help="prune the local cache folder to this size (default 512M)")
    b.add_argument("--catalogue", metavar="FILE.pdf", help="also write every design into one PDF with an index")
    b.add_argument("--site", metavar="DIR", help="also write a static gallery of the designs (index, a page each) into DIR")
    b.add_argument("--shard", metavar="I/N", help="build only the I-th of N shares of the scenes (CI matrices), balanced by their last CPU times")
    b.add_argument("--timings", metavar="FILE", help="with --shard: the timing history to balance by (default OUT/manifest.timings.json, written by `papercut catalogue`)")
    b.add_argument("--check", action="store_true", help="exit 1 if an output is missing or out of date; write nothing")
    b.add_argument("--force", action="store_true", help="rebuild scenes even when they are up to date")
    b.add_argument("--warn", metavar="RULES", help="report these manufacturability rules as warnings: bridge,strip,hole,web or all")
    b.add_argument("-q", "--quiet", action="store_true", help="print only errors, and the summary line when a scene failed")
    b.set_defaults(func=cmd_build)

    m = sub.add_parser("catalogue", help="merge the output folders of a sharded build into one (manifest, catalogue, site)")
    m.add_argument("shards", nargs="+", metavar="SHARD_DIR", help="the output folders of `papercut build --shard I/N`")
    m.add_argument("-o", "--out", required=True, help="the folder to merge into")
    m.add_argument("--catalogue", metavar="FILE.pdf", help="also write every design into one PDF with an index")
    m.add_argument("--site", metavar="DIR", help="also write a static gallery of the designs into DIR")
    m.add_argument("-q", "--quiet", action="store_true", help="print only errors")
    m.set_defaults(func=cmd_catalogue)

    c = sub.add_parser("check", help="validate scenes without writing anything")
    c.add_argument("scenes", nargs="+", help="scene files, folders or globs")
    c.add_argument(
        "--design", action="store_true", help="also evaluate the design and check it is one piece"
    )
    c.add_argument("--allow-dir", action="append", default=[], help="also allow reading files below this folder")
    c.add_argument("--markup", metavar="FILE.pdf", help="with --design: a page showing each violation in red")
    c.add_argument("--warn", metavar="RULES", help="with --design: report these rules as warnings (bridge,strip,hole,web or all)")
    _cache_options(c, "with --design: ")
    c.add_argument("--cache-size", default="512M", type=_size, help="with --design: the cache's size bound (default 512M)")
    c.add_argument("-q", "--quiet", action="store_true", help="print only errors (no 'ok' lines, warnings or notes)")
    c.set_defaults(func=cmd_check)

    w = sub.add_parser("watch", help="rebuild a scene on every save, with a PNG preview")
    w.add_argument("scene", help="the scene file to watch")
    w.add_argument("-o", "--out", default="build", help="output folder, with the PNG preview (default: build)")
    w.add_argument("--interval", type=float, default=0.3, help="seconds between looks (default 0.3)")
    w.add_argument("--max-builds", type=int, default=None, help="stop after this many builds (scripts, tests)")
    w.add_argument("--cache", default=_default_cache(), help="node cache folder (default: $PAPERCUT_CACHE or ~/.cache/papercut_compiler)")
    w.add_argument("--no-cache", action="store_true", help="evaluate every node afresh on every save")
    w.add_argument("--allow-dir", action="append", default=[], help="also allow reading files below this folder")
    w.set_defaults(func=cmd_watch)

    v = sub.add_parser("preview", help="a live picture of the design in the browser, redrawn on every save")
    v.add_argument("scene", help="the scene file to show")
    v.add_argument("--port", type=int, default=0, help="port on 127.0.0.1 (default: a free one)")
    v.add_argument("--open", action="store_true", help="open the page in the web browser")
    v.add_argument("--interval", type=float, default=0.3, help="seconds between looks at the files (default 0.3)")
    v.add_argument("--cache", default=_default_cache(), help="node cache folder (default: $PAPERCUT_CACHE or ~/.cache/papercut_compiler)")
    v.add_argument("--no-cache", action="store_true", help="evaluate every node afresh on each save")
    v.add_argument("--allow-dir", action="append", default=[], help="also allow reading files below this folder")
    v.set_defaults(func=cmd_preview)

    lsp = sub.add_parser("lsp", help="run the language server for editors (LSP over stdio)")
    lsp.add_argument("--cache", default=_default_cache(), help="node cache folder, as build's")
    lsp.add_argument("--no-cache", action="store_true", help="evaluate every node afresh")
    lsp.add_argument("--allow-dir", action="append", default=[], help="also allow reading files below this folder")
    lsp.add_argument(
        "--preview",
        choices=["on-open", "on-request"],
        default="on-request",
        help="open each scene's live preview in the browser when the editor opens it, or only from "
        "the code lens at the top of the scene (default)",
    )
    lsp.set_defaults(func=cmd_lsp)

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
    try:
        code = ns.func(ns)
    except BrokenPipeError:  # `papercut schema | head`: the reader went away mid-output
        _mute_output()
        return EXIT_PIPE
    try:
        sys.stdout.flush()
    except BrokenPipeError:  # the work is done; only its last words went unheard
        _mute_output()
    return code


GC_THRESHOLD = (10_000, 10, 10)
"""The collector's thresholds for a run of the command line (Python's are 700, 10, 10).
Imports and pydantic's schema building allocate a few hundred thousand objects that live
until the exit, and at 700 the collector walks them again and again: about 180 collections
and 60-75 ms of CPU in a cold build of an example scene; at 10,000, about 9 and 17 ms. Cyclic
garbage waits for at most 10,000 allocations more before it is freed."""


def run() -> int:
    """The command line's entry point (`papercut`, `python -m papercut_compiler`): the
    collector's thresholds raised (GC_THRESHOLD), `main()`,
    then the process's objects are frozen out of the garbage collector, so that the
    interpreter's exit does not walk and free the tens of thousands of objects a build leaves
    (pydantic's validators, numpy's and shapely's modules, the design): a tenth of a second of
    CPU per run, for memory the process is about to give back anyway. Atexit handlers still
    run and the standard streams are still flushed; outputs are written and closed before
    `main()` returns. `main()` itself leaves the collector alone (tests call it in-process)."""
    import gc

    gc.set_threshold(*GC_THRESHOLD)
    code = main()
    gc.freeze()
    return code


if __name__ == "__main__":  # pragma: no cover
    sys.exit(run())
