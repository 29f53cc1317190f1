"""Run generated cases through the CLI and judge each: `check` runs batched, builds in a pool.

A `check` batch is one process given a warm-up scene and then many cases; its merged output
is split per file at each file's last line (`PATH: ok`, the count line, or the internal-error
line), and each file is timed by the process's CPU time read as those lines arrive. A batch that hangs or dies
is attributed to the file it was on, and the files after it run again in a new batch; a batch
whose output cannot be split, or whose exit code disagrees with its files', runs its files one
by one. A build case is built with `--no-cache`, then twice with a private cache (cold, then
warm into another folder): the three must agree in exit code and in every output byte.
"""

from __future__ import annotations

import json
import resource
import shutil
import statistics
import time
from collections import Counter
from collections.abc import Callable, Iterable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

from .mutate import ROOT, Case, make_case
from .oracle import (
    COUNTS,
    INTERNAL,
    REFUSAL_MB,
    Problem,
    has_error,
    judge_code,
    judge_lines,
    judge_refusal,
)
from .runner import Run, child_env, run_cli

CHECK_SECONDS = 20.0  # one file of a check batch, at most
HANG_SECONDS = 120.0  # a file that outlasted its batch's limit, alone
BUILD_SECONDS = 90.0  # one build, at most
WARM_NAME = "warmup.yaml"
WARM = (
    "version: 1\nname: warm-up\nsheet: {width: 50mm, height: 50mm}\n"
    "design: {kind: circle, center: [25, 25], radius: 10}\n"
)
REFUSED = "version: 1\n"  # a scene error found at once: the start-up time of a refusal


@dataclass
class Result:
    """The verdict on one case."""

    case: Case
    command: str  # check or build
    code: int
    seconds: float  # the case's own CPU time (start-up excluded)
    rss_mb: float  # peak RSS of the process that ran it (a batch's, for batched checks)
    problems: list[Problem]
    output: str
    args: str = ""

    @property
    def failed(self) -> bool:
        return bool(self.problems)


class Workspace:
    """A private folder: the cases beside a copy of the scenes' images, output folders, caches,
    a home and a temporary folder of its own."""

    def __init__(self, root: Path, timed: bool = True, package_root: Path | None = None):
        self.root = root
        self.timed = timed  # judge refusals' time and memory (bench: yes; tests: no timed asserts)
        self.scenes = root / "s"
        self.out = root / "out"
        self.scenes.mkdir(parents=True, exist_ok=True)
        self.out.mkdir(exist_ok=True)
        images = self.scenes / "images"
        if not images.exists():
            shutil.copytree(ROOT / "scenes" / "images", images)
        (self.scenes / WARM_NAME).write_text(WARM)
        (self.scenes / "refused.yaml").write_text(REFUSED)
        self.env = child_env(root, package_root)
        self.check_startup = 0.0
        self.build_startup = 0.0

    def measure_startup(self) -> None:
        """The least CPU time of a `check` and of a refused `build`: subtracted from a single
        run's CPU time, so that a refusal is timed without Python's start-up. CPU time, not
        wall time: the machine is shared, and a refusal's cost is its own work."""
        checks = [run_cli(["check", WARM_NAME], self.scenes, self.env, 60).cpu for _ in range(3)]
        builds = [
            run_cli(["build", "refused.yaml", "-o", str(self.out / "refused"), "--no-cache"], self.scenes, self.env, 60).cpu
            for _ in range(3)
        ]
        self.check_startup, self.build_startup = min(checks), min(builds)

    def write(self, case: Case) -> str:
        (self.scenes / case.name).write_bytes(case.data)
        return case.name


# -- check ----------------------------------------------------------------------------------


def _is_end(line: str) -> bool:
    return line.endswith(": ok") or bool(COUNTS.match(line)) or INTERNAL in line


def _segments(run: Run, paths: list[str]):
    """Completed files' (lines, CPU seconds at their end) in order, and the lines of the file
    in progress."""
    done: list[tuple[list[str], float]] = []
    cur: list[str] = []
    for (_, line), cpu in zip(run.lines, run.line_cpu, strict=True):
        k = len(done)
        if not cur and k > 0 and line == f"{paths[k - 1]}: ok":
            done[-1][0].append(line)  # warnings, their count, then ok
            continue
        cur.append(line)
        if (k < len(paths) and line == f"{paths[k]}: ok") or COUNTS.match(line) or INTERNAL in line:
            done.append((cur, cpu))
            cur = []
    return done, cur


def _check_code(lines: list[str], path: str) -> int:
    if any(INTERNAL in line for line in lines):
        return 3
    return 2 if has_error(lines, path) else 0


def _judge_check(ws: Workspace, case: Case, lines: list[str], code: int, seconds: float, rss: float, timed_out=False) -> Result:
    problems = judge_code(code, timed_out, lines) + judge_lines(lines, case.name, case.data, "check")
    if code in (1, 2) and not has_error(lines, case.name):
        problems.append(Problem("positionless", f"exit {code} without a positioned error"))
    if code == 0 and f"{case.name}: ok" not in lines:
        problems.append(Problem("exit", "exit 0 without 'ok'"))
    if ws.timed and not timed_out and code >= 0:
        problems += judge_refusal(code, seconds, 0.0)
    return Result(case, "check", code, seconds, rss, _unique(problems), "\n".join(lines), f"check {case.name}")


def _unique(problems: list[Problem]) -> list[Problem]:
    return list(dict.fromkeys(problems))


def check_one(ws: Workspace, case: Case, timeout: float = CHECK_SECONDS + 5) -> Result:
    """`papercut check CASE` alone."""
    name = ws.write(case)
    run = run_cli(["check", name], ws.scenes, ws.env, timeout)
    lines = [text for _, text in run.lines]
    result = _judge_check(ws, case, lines, run.code, max(0.0, run.cpu - ws.check_startup), run.rss_mb, run.timed_out)
    if run.code == 2 and ws.timed:
        result.problems = _unique(result.problems + judge_refusal(2, 0.0, run.rss_mb))
    return result


def check_batch(ws: Workspace, cases: list[Case]) -> list[Result]:
    """`papercut check WARMUP CASE...`, split per file; see the module docstring."""
    results: list[Result] = []
    pending = list(cases)
    while pending:
        names = [ws.write(c) for c in pending]
        paths = [WARM_NAME, *names]
        run = run_cli(
            ["check", *paths], ws.scenes, ws.env, timeout=60 + CHECK_SECONDS * len(paths),
            idle=CHECK_SECONDS, progress=_is_end,
        )  # fmt: skip
        done, rest = _segments(run, paths)
        finished = run.code >= 0 and not run.timed_out
        if not done or (finished and (len(done) != len(paths) or rest)):
            return results + [check_one(ws, c) for c in pending]
        codes = []
        t_prev = done[0][1]
        batch: list[Result] = []
        for (lines, t_end), case in zip(done[1:], pending, strict=False):
            code = _check_code(lines, case.name)
            codes.append(code)
            seconds = t_end - t_prev if t_end >= 0 and t_prev >= 0 else -1.0
            batch.append(_judge_check(ws, case, lines, code, seconds, run.rss_mb))
            t_prev = t_end
        if finished:
            if run.code != max(codes, default=0) or (run.rss_mb > REFUSAL_MB and 2 in codes):
                return results + [check_one(ws, c) for c in pending]
            # a file whose CPU time was not sampled (the process had gone) is timed alone
            return results + [check_one(ws, r.case) if r.seconds < 0 else r for r in batch]
        # the batch hung or died on the file after the last one it finished: that file alone,
        # with a longer limit (on a busy machine a slow refusal can outlast the batch's)
        k = len(done) - 1
        culprit = pending[k]
        results += batch
        if run.timed_out:
            results.append(check_one(ws, culprit, HANG_SECONDS))
        else:
            results.append(_judge_check(ws, culprit, rest, run.code, 0.0, run.rss_mb))
        pending = pending[k + 1 :]
    return results


# -- build ----------------------------------------------------------------------------------


def _tree(folder: Path) -> dict[str, bytes]:
    if not folder.exists():
        return {}
    return {p.relative_to(folder).as_posix(): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


def _compare(a: dict[str, bytes], b: dict[str, bytes], what: str) -> list[Problem]:
    if set(a) != set(b):
        return [Problem("cache mismatch", f"{what}: files {sorted(set(a) ^ set(b))}")]
    differ = [k for k in a if a[k] != b[k]]
    return [Problem("cache mismatch", f"{what}: bytes of {differ}")] if differ else []


def build_case(ws: Workspace, case: Case) -> Result:
    """The build oracle: a cold `--no-cache` build, then a cold and a warm cached one."""
    name = ws.write(case)
    base = ws.out / case.name.removesuffix(".yaml")
    shutil.rmtree(base, ignore_errors=True)
    cold, cached, warm, cache = base / "cold", base / "cached", base / "warm", base / "cache"

    def build(out: Path, *extra: str) -> Run:
        args = ["build", name, "-o", str(out), "-j", "1", *extra]
        return run_cli(args, ws.scenes, ws.env, BUILD_SECONDS)

    first = build(cold, "--no-cache")
    lines = [t for _, t in first.lines]
    problems = judge_code(first.code, first.timed_out, lines) + judge_lines(lines, name, case.data, "build")
    if first.code in (1, 2) and not has_error(lines, name):
        problems.append(Problem("positionless", f"exit {first.code} without a positioned error"))
    if first.code != 0 and _tree(cold):
        problems.append(Problem("written", f"exit {first.code} but wrote {sorted(_tree(cold))[:5]}"))
    seconds = max(0.0, first.cpu - ws.build_startup)
    if ws.timed:
        problems += judge_refusal(first.code, seconds, first.rss_mb)
    output = "\n".join(lines)
    if first.code in (0, 1) and not first.timed_out:
        second, third = build(cached, "--cache", str(cache)), build(warm, "--cache", str(cache))
        for label, run in (("cached cold", second), ("cached warm", third)):
            if run.code != first.code:
                problems.append(Problem("cache mismatch", f"{label} exit {run.code}, --no-cache exit {first.code}"))
                output += f"\n--- {label} ---\n" + run.text
        reference = _tree(cold)
        problems += _compare(reference, _tree(cached), "cached cold")
        problems += _compare(reference, _tree(warm), "cached warm")
    shutil.rmtree(base, ignore_errors=True)
    return Result(case, "build", first.code, seconds, first.rss_mb, _unique(problems), output, f"build {name} -o OUT --no-cache")


# -- campaigns ------------------------------------------------------------------------------


@dataclass
class Summary:
    """Everything a campaign found, and how fast."""

    results: list[Result] = field(default_factory=list)
    check_seconds: float = 0.0
    build_seconds: float = 0.0
    check_startup: float = 0.0
    build_startup: float = 0.0
    check_cpu: float = 0.0  # CPU seconds of all the phase's CLI processes
    build_cpu: float = 0.0
    options_seconds: float = 0.0  # the command-line cases (options.py), timed by wall clock
    options_cpu: float = 0.0

    def of(self, command: str) -> list[Result]:
        return [r for r in self.results if r.command == command]

    @property
    def failures(self) -> list[Result]:
        return [r for r in self.results if r.failed]

    def categories(self) -> Counter:
        return Counter(p.category for r in self.results for p in r.problems)

    def signatures(self) -> Counter:
        return Counter(p.signature() for r in self.results for p in r.problems)

    def report(self) -> str:
        out = []
        phases = (
            ("check", self.check_seconds, self.check_cpu),
            ("build", self.build_seconds, self.build_cpu),
            ("options", self.options_seconds, self.options_cpu),
        )
        for command, seconds, cpu in phases:
            rs = self.of(command)
            if not rs:
                continue
            codes = Counter(r.code for r in rs)
            rate = len(rs) / seconds if seconds else 0.0
            out.append(
                f"{command}: {len(rs)} cases in {seconds:.0f} s ({rate:.1f} cases/s; "
                f"{cpu / len(rs):.3f} CPU s a case); exit codes "
                + ", ".join(f"{k}: {v}" for k, v in sorted(codes.items()))
            )
            refusals = [r for r in rs if r.code == 2]
            if refusals and command != "options":
                slow = max(refusals, key=lambda r: r.seconds)
                big = max(refusals, key=lambda r: r.rss_mb)
                med = statistics.median(r.seconds for r in refusals)
                out.append(
                    f"  refusals: {len(refusals)}, median {med * 1000:.0f} ms, slowest {slow.seconds:.2f} s "
                    f"({slow.case.name}), largest {big.rss_mb:.0f} MB peak ({big.case.name}"
                    + (", the batch's peak)" if command == "check" else ")")
                )
        out.append(f"  start-up subtracted: check {self.check_startup:.2f} s, build {self.build_startup:.2f} s")
        cats = self.categories()
        names = ("internal", "hang", "crash", "memory", "positionless", "multiline", "control",
                 "wrong file", "exit", "written", "slow refusal", "large refusal", "cache mismatch")  # fmt: skip
        out.append("problems: " + ", ".join(f"{n}: {cats.get(n, 0)}" for n in names))
        out.append(f"failing cases: {len(self.failures)} of {len(self.results)}")
        for sig, n in self.signatures().most_common(40):
            out.append(f"  {n:5d}  {sig}")
        return "\n".join(out)

    def save(self, folder: Path) -> None:
        for r in self.failures:
            save_result(r, folder)


def save_result(r: Result, folder: Path) -> None:
    """A failing case as CASE.yaml (its exact bytes) and CASE.txt (how to rerun it, what
    failed, what it printed)."""
    folder.mkdir(parents=True, exist_ok=True)
    stem = r.case.name.removesuffix(".yaml")
    (folder / r.case.name).write_bytes(r.case.data)
    info = {
        "seed": r.case.seed, "index": r.case.index, "command": r.command, "base": r.case.base,
        "mutations": r.case.mutations, "exit": r.code, "seconds": round(r.seconds, 3),
        "rss_mb": round(r.rss_mb, 1), "problems": [p.signature() for p in r.problems],
        "details": [p.detail for p in r.problems], "rerun": f"papercut {r.args}",
    }  # fmt: skip
    (folder / f"{stem}.txt").write_text(json.dumps(info, indent=1) + "\n\n" + r.output[-6000:] + "\n")


def _children_cpu() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def _chunks(items: list, n: int) -> Iterable[list]:
    for i in range(0, len(items), n):
        yield items[i : i + n]


def run_campaign(
    seed: int,
    check_cases: int,
    build_cases: int,
    ws: Workspace,
    jobs: int = 2,
    batch: int = 40,
    log: Callable[[str], None] | None = None,
    on_result: Callable[[Result], None] | None = None,
    stop_after: float | None = None,
    make: Callable[..., Case] = make_case,
) -> Summary:
    """Generate and judge `check_cases` check cases and `build_cases` build cases of `seed`
    (made by `make`: mutate.make_case, or layered.make_layered_case); with `stop_after`
    seconds, cases not started by then are left out of the summary."""
    deadline = time.monotonic() + stop_after if stop_after else float("inf")
    if ws.timed and not ws.check_startup:
        ws.measure_startup()
    summary = Summary(check_startup=ws.check_startup, build_startup=ws.build_startup)
    say = log or (lambda _: None)
    t0, cpu0 = time.monotonic(), _children_cpu()

    def checks(indices: list[int]) -> list[Result]:
        if time.monotonic() > deadline:
            return []
        return check_batch(ws, [make(seed, i) for i in indices])

    def build(i: int) -> Result | None:
        if time.monotonic() > deadline:
            return None
        return build_case(ws, make(seed, i, build=True))

    with ThreadPoolExecutor(jobs) as pool:
        for n, results in enumerate(pool.map(checks, _chunks(list(range(check_cases)), batch))):
            summary.results.extend(results)
            for r in results if on_result else ():
                on_result(r)
            say(f"check batch {n + 1}: {sum(r.failed for r in results)} failing of {len(results)}")
    summary.check_seconds, summary.check_cpu = time.monotonic() - t0, _children_cpu() - cpu0
    t0, cpu0 = time.monotonic(), _children_cpu()
    with ThreadPoolExecutor(jobs) as pool:
        for n, result in enumerate(pool.map(build, range(build_cases))):
            if result is None:
                continue
            summary.results.append(result)
            if on_result:
                on_result(result)
            if result.failed or (n + 1) % 25 == 0:
                say(f"build {n + 1}/{build_cases} {result.case.name}: exit {result.code} {[p.signature() for p in result.problems]}")
    summary.build_seconds, summary.build_cpu = time.monotonic() - t0, _children_cpu() - cpu0
    return summary
