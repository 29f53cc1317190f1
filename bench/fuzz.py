"""The scene fuzzer at scale: generated bad scenes through the real CLI, counted by outcome.

    python bench/fuzz.py --check-cases 10000 --build-cases 1000 --seed 1 --save fuzz-failures/

prints the exit codes of check and build cases, the problems the oracle found (internal errors,
hangs, positionless or multi-line errors, slow or large refusals, cache mismatches, ...) with
their most common signatures, and the throughput. `--save DIR` writes every failing case
(its bytes and a .txt saying how to rerun it and what it printed). A case is (seed, index):
`--only INDEX` reruns one. Runs at most `--jobs` CLI processes at once (default 2).

    python bench/fuzz.py --mode lsp [--seed 1] [--scenes 'scenes/**/*.yaml'] [--chars 40] [--deletions 10] [--pauses 0.05] [--deep 3]

replays every example scene being typed into one `papercut lsp` (tests/fuzz/lsp.py) and prints,
per scene and in all, the changes sent (cases), the failures, and the slowest answer to a
request made during the storm.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from tests.fuzz.campaign import Workspace, build_case, check_one, run_campaign, save_result  # noqa: E402
from tests.fuzz.layered import make_layered_case  # noqa: E402
from tests.fuzz.mutate import make_case  # noqa: E402

MAKERS = {"all": make_case, "layered": make_layered_case}


def run_options(summary, seed: int, n: int, ws: Workspace, keep, log) -> None:
    """The command-line cases of `seed`, one at a time, into `summary`."""
    from tests.fuzz.campaign import _children_cpu
    from tests.fuzz.options import make_option_case, plain_build_wall, run_option_case

    t0, cpu0 = time.monotonic(), _children_cpu()
    plain = plain_build_wall(ws)
    for i in range(n):
        result = run_option_case(ws, make_option_case(seed, i), plain)
        summary.results.append(result)
        keep(result)
        if log and result.failed:
            log(f"options {i}: {result.args[:120]}: exit {result.code} {[p.signature() for p in result.problems]}")
    summary.options_seconds, summary.options_cpu = time.monotonic() - t0, _children_cpu() - cpu0


def run_lsp(seed: int, pattern: str, chars: int, deletions: int, cache: Path, timeout: float, pauses: float, deep: int) -> int:
    """The language server fuzzed with every scene matching `pattern` being typed, one
    server for all; a line per scene, then the totals. 1 if anything failed."""
    import asyncio
    import glob

    from papercut_compiler.lsp.client import SceneClient
    from tests.fuzz.lsp import replay, storm

    root = Path(__file__).resolve().parent.parent
    scenes = sorted(Path(p) for p in glob.glob(str(root / pattern), recursive=True))

    async def go() -> list:
        results = []
        async with SceneClient("--cache", str(cache), related=False, keep_log=True) as c:
            for path in scenes:
                name = str(path.relative_to(root))
                texts = storm(path.read_text(encoding="utf-8"), f"{seed}:{name}", chars, deletions)
                r = await replay(c, path, texts, f"{seed}:{name}", timeout=timeout, pauses=pauses, deep=deep)
                kind, slow = r.slowest
                print(
                    f"{name}: {r.events} changes, {r.saved} saves, {r.reopened} reopens, {len(r.checked)} whole checks, "
                    f"{len(r.sets)} sets published, {len(r.answers)} answers "
                    f"(slowest {kind} {slow:.3f} s), {r.seconds:.1f} s wall, server {r.server_cpu or 0:.2f} s CPU, "
                    f"{len(r.failures)} failures",
                    flush=True,
                )
                for f in r.failures:
                    print("    " + f.replace("\n", "\n    ")[:3000], flush=True)
                results.append(r)
        return results

    t0, cpu0 = time.monotonic(), time.process_time()
    results = asyncio.run(go())
    cases = sum(r.events for r in results)
    failures = sum(len(r.failures) for r in results)
    server_cpu = sum(r.server_cpu or 0 for r in results)
    kind, slow, where = max(((*r.slowest, r.scene) for r in results), key=lambda a: a[1], default=("none", 0.0, "-"))
    print(
        f"lsp: {len(results)} scenes, {cases} cases (changes), {failures} failures, "
        f"{sum(len(r.answers) for r in results)} answers during the storms, slowest {kind} {slow:.3f} s "
        f"({Path(where).name}); {time.monotonic() - t0:.0f} s wall, the server {server_cpu:.1f} s CPU, "
        f"{time.process_time() - cpu0:.1f} s CPU here"
    )
    return 1 if failures else 0


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--check-cases", type=int, default=1000)
    p.add_argument("--build-cases", type=int, default=100)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--jobs", type=int, default=2)
    p.add_argument("--batch", type=int, default=40, help="check cases per CLI process")
    p.add_argument("--save", type=Path, help="write each failing case here")
    p.add_argument("--work", type=Path, help="workspace folder (default: a temporary one)")
    p.add_argument("--only", type=int, help="rerun the case of this index alone (check and build)")
    p.add_argument("--triage", type=Path, metavar="SAVED", help="rerun the cases saved in SAVED, shrink one per kind of failure into --corpus-out")
    p.add_argument("--corpus-out", type=Path, default=Path("fuzz-triage"))
    p.add_argument("--package", type=Path, help="run the papercut_compiler below this folder (default: this tree's)")
    p.add_argument("--stop-after", type=float, metavar="SECONDS", help="start no case after this long (the report counts the cases run)")
    p.add_argument("--option-cases", type=int, default=0, help="hostile command lines (tests/fuzz/options.py): --cache URLs, --shard, catalogue folders")
    p.add_argument("--mode", choices=[*sorted(MAKERS), "lsp"], default="all", help="all: the example scenes; layered: layered and bridged scenes (tests/fuzz/layered.py); lsp: the language server, every example scene typed into it (tests/fuzz/lsp.py)")
    p.add_argument("--scenes", default="scenes/**/*.yaml", help="with --mode lsp: the scenes to type (a glob below the repository)")
    p.add_argument("--chars", type=int, default=40, help="with --mode lsp: prefixes cut at this many sampled characters per scene (besides every line end)")
    p.add_argument("--deletions", type=int, default=10, help="with --mode lsp: lines deleted, one at a time, per scene")
    p.add_argument("--pauses", type=float, default=0.05, help="with --mode lsp: the fraction of changes followed by a pause in typing (the half-typed design is evaluated)")
    p.add_argument("--deep", type=int, default=3, help="with --mode lsp: whole checks of half-typed texts per scene compared with check --design's")
    p.add_argument("--timeout", type=float, default=600, help="with --mode lsp: seconds to wait for each answer and each scene's last full check")
    p.add_argument("-v", "--verbose", action="store_true")
    ns = p.parse_args()
    if ns.mode == "lsp":
        with tempfile.TemporaryDirectory(prefix="papercut-lsp-fuzz-") as tmp:
            return run_lsp(ns.seed, ns.scenes, ns.chars, ns.deletions, ns.work or Path(tmp), ns.timeout, ns.pauses, ns.deep)
    make = MAKERS[ns.mode]
    with tempfile.TemporaryDirectory(prefix="papercut-fuzz-") as tmp:
        work = ns.work or Path(tmp)
        if ns.triage is not None:
            import subprocess

            from tests.fuzz.triage import triage

            commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True).stdout.strip()
            ws = Workspace(work, package_root=ns.package)
            ws.measure_startup()
            triage(ws, ns.triage, ns.corpus_out, commit or "?")
            return 0
        if ns.only is not None:
            ws = Workspace(work, package_root=ns.package)
            ws.measure_startup()
            for result in (check_one(ws, make(ns.seed, ns.only)), build_case(ws, make(ns.seed, ns.only, build=True))):
                print(f"{result.case.name} ({result.case.base}; {result.case.mutations}): exit {result.code}")
                print(f"  problems: {[p.signature() for p in result.problems]}")
                print("  " + result.output.replace("\n", "\n  ")[-3000:])
            return 0
        t0 = time.monotonic()
        log = (lambda m: print(m, file=sys.stderr, flush=True)) if ns.verbose else None
        def keep(result) -> None:
            if ns.save and result.failed:
                save_result(result, ns.save)

        summary = run_campaign(ns.seed, ns.check_cases, ns.build_cases, Workspace(work, package_root=ns.package), ns.jobs, ns.batch, log, keep, ns.stop_after, make)
        if ns.option_cases:
            run_options(summary, ns.seed, ns.option_cases, Workspace(work / "options", package_root=ns.package), keep, log)
        print(summary.report())
        total = len(summary.results)
        print(f"total: {total} cases in {time.monotonic() - t0:.0f} s at -j {ns.jobs}")
        if ns.save:
            print(f"saved {len(summary.failures)} failing cases to {ns.save}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
