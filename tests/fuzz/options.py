"""Hostile command lines: `--cache` URLs, `--cache-mode`, `--cache-timeout`, `--shard`, and
`papercut catalogue` given bad shard folders.

A case is (seed, index) as in mutate.py: `make_option_case` picks one of three families and
the values, `run_option_case` sets up what it needs in the workspace (a fresh local cache
level, a copy of a good shard folder corrupted one way) and runs the real CLI. A remote that
cannot be reached is given `--cache-timeout` of at most 2 s and only loopback ports nothing
listens on, or names that do not resolve, so no case waits on the network for long. The oracle:
exit 0, 1 or 2; no traceback; every line a build line, a diagnostic about the scene, a one-line
`papercut: ...` message or argparse's usage; nothing in the output folder after a refusal;
no run longer than a build plus the remote's timeouts.
"""

from __future__ import annotations

import json
import random
import re
import shutil
from dataclasses import dataclass, field
from pathlib import Path

from .campaign import WARM_NAME, Result, Workspace, _tree
from .mutate import Case
from .oracle import TALLY, Problem, judge_code, judge_lines
from .runner import run_cli

OPTION_SECONDS = 90.0
NETWORK_SLACK = 20.0  # seconds a run may take beyond a plain build of the warm-up scene

HOSTS = ("127.0.0.1:9", "localhost:1", "[::1]:9", "no-such-host.invalid", "x.invalid:443")
URLS = (
    "s3://KEY:SECRET@bucket/p", "https://user:pw@{host}/c", "https://{host}/c?token=abc",
    "https://{host}/c#frag", "ftp://{host}/c", "gopher://x", "s3://", "s3://A_B/x", "s3://ab/x",
    "s3://" + "b" * 64 + "/x", "s3a://bucket.with.dots/p", "https://", "https://:80/x",
    "https://{host}:99999/x", "https://{host}:-1/x", "https://{host}:abc/x", "https://[::1/x",
    "https://a b/x", "https://%ff/x", "https://xn--/x", "http://example.invalid/x",
    "http://127.0.0.1:9/x", "https://{host}/" + "a" * 3000, "https://{host}/%00x",
    "https://{host}/%2e%2e/%2e%2e/etc", "HTTPS://{host}/x", "s3://bucket/\u202ex",
    "file://{work}/filecache", "file://", "file:relative", "://x", "s3:/bucket/x",
    "{work}/plain cache dir", "{work}/a-file-not-a-folder", "",
)  # fmt: skip
MODES = ("read", "write", "readwrite", "READ", "", "none", "rw")
TIMEOUTS = ("1", "0.5", "2", "0", "-1", "nan", "inf", "1e309", "601", "x", "1e-300")
SHARDS = ("1/1", "1/2", "2/2", "0/0", "0/3", "3/2", "1/0", "-1/3", "a/b", "1/99999999999999999999",
          "1/3/4", "", "1", "/", "1/1e3", "½/2", "\u0661/\u0662", " 1/2", "1 /2", "2/1000000")  # fmt: skip
CORRUPTIONS = (
    "missing folder", "a file", "empty folder", "no record", "record not JSON", "record is a list",
    "record huge", "record wrong types", "record outside path", "record absolute path",
    "output missing", "output changed", "same shard twice", "other plan", "out is the shard",
    "out is a file", "manifest not JSON", "record of 2 shards", "symlink out",
)  # fmt: skip


@dataclass
class OptionCase:
    """One command line: its family, its arguments (with {work} for the workspace) and what
    the setup does first."""

    seed: int
    index: int
    family: str  # cache, shard or catalogue
    args: list[str]
    setup: str = ""
    notes: list[str] = field(default_factory=list)

    @property
    def name(self) -> str:
        return f"o{self.seed}_{self.index}"


def make_option_case(seed: int, index: int) -> OptionCase:
    rng = random.Random(f"{seed}:{index}:options")
    family = rng.choice(("cache", "cache", "cache", "shard", "catalogue", "catalogue"))
    if family == "cache":
        url = rng.choice(URLS).replace("{host}", rng.choice(HOSTS))
        args = ["build", WARM_NAME, "-o", "{out}", "--cache", url, "--cache-local", "{work}/local", "--force"]
        if rng.random() < 0.4:
            args += ["--cache-mode", rng.choice(MODES)]
        args += ["--cache-timeout", rng.choice(TIMEOUTS) if rng.random() < 0.3 else rng.choice(("0.5", "1", "2"))]
        if rng.random() < 0.2:
            args += ["--cache-size", rng.choice(("0", "-1", "1e400", "x", "1K", "5G", "9" * 40))]
        return OptionCase(seed, index, family, args, notes=[f"--cache {url!r}"])
    if family == "shard":
        shard = rng.choice(SHARDS)
        args = ["build", WARM_NAME, "-o", "{out}", "--no-cache", "--shard", shard]
        if rng.random() < 0.3:
            args += ["--timings", rng.choice(("{work}/timings.json", "{work}/missing.json", "{work}", "/dev/null"))]
        return OptionCase(seed, index, family, args, "timings" if "--timings" in args else "", [f"--shard {shard!r}"])
    corruption = rng.choice(CORRUPTIONS)
    args = ["catalogue", "{shard}", "-o", "{out}"]
    if corruption == "same shard twice":
        args = ["catalogue", "{shard}", "{shard}-copy", "-o", "{out}"]
    elif corruption == "out is the shard":
        args = ["catalogue", "{shard}", "-o", "{shard}"]
    if rng.random() < 0.2:
        args += ["--catalogue", "{out}/all.pdf"]
    return OptionCase(seed, index, family, args, corruption, [corruption])


def _good_shard(ws: Workspace) -> Path:
    """A shard folder of the warm-up scene built as shard 1 of 1 (made once a workspace)."""
    good = ws.root / "good-shard"
    if not (good / "manifest.shard-1-of-1.json").exists():
        shutil.rmtree(good, ignore_errors=True)
        run_cli(["build", WARM_NAME, "-o", str(good), "--no-cache", "--shard", "1/1", "-q"], ws.scenes, ws.env, OPTION_SECONDS)
    return good


def _corrupt(ws: Workspace, case: OptionCase, shard: Path, out: Path) -> None:
    what = case.setup
    rng = random.Random(f"{case.seed}:{case.index}:corrupt")
    if what == "missing folder":
        return
    if what == "a file":
        shard.write_text("not a folder\n")
        return
    shard.mkdir(parents=True)
    if what == "empty folder":
        return
    shutil.copytree(_good_shard(ws), shard, dirs_exist_ok=True)
    record = shard / "manifest.shard-1-of-1.json"
    data = json.loads(record.read_text())
    if what == "same shard twice":  # a copy in a second folder (the same folder twice is one)
        shutil.copytree(shard, shard.with_name(shard.name + "-copy"))
    if what == "no record":
        record.unlink()
    elif what == "record not JSON":
        record.write_text(rng.choice(("{", "", "\x00\x01", "[1, 2", "nan", "\ufeff{}")))
    elif what == "record is a list":
        record.write_text(rng.choice(("[]", "null", "1", '"x"', "{}")))
    elif what == "record huge":
        record.write_text('{"pad": "' + "x" * (40 << 20) + '"}')
    elif what == "record wrong types":
        key = rng.choice(sorted(data))
        data[key] = rng.choice((None, [], {}, "x", -1, 10**30, 1.5, True))
        record.write_text(json.dumps(data))
    elif what in ("record outside path", "record absolute path"):
        bad = "../../../etc/passwd" if what == "record outside path" else "/etc/passwd"
        target = rng.choice(("plan", "built"))
        if target == "plan":
            data["plan"][0][rng.choice(("scene", "out"))] = bad
        else:
            data["built"] = {bad: data["built"]["warmup.yaml"]}
        record.write_text(json.dumps(data))
    elif what == "output missing":
        next(p for p in sorted(shard.iterdir()) if p.suffix == ".pdf").unlink()
    elif what == "output changed":
        p = next(p for p in sorted(shard.iterdir()) if p.suffix == ".svg")
        p.write_bytes(p.read_bytes() + b"<!-- x -->")
    elif what == "other plan":
        data["plan"].append({"out": ".", "scene": "other.yaml", "shard": 1})
        record.write_text(json.dumps(data))
    elif what == "out is a file":
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text("a file\n")
    elif what == "manifest not JSON":
        (shard / "manifest.json").write_text("{")
    elif what == "record of 2 shards":
        data["of"] = 2
        data["plan"].append({"out": ".", "scene": "other.yaml", "shard": 2})
        record.rename(shard / "manifest.shard-1-of-2.json")
        (shard / "manifest.shard-1-of-2.json").write_text(json.dumps(data))
    elif what == "symlink out":
        p = next(p for p in sorted(shard.iterdir()) if p.suffix == ".plt")
        p.unlink()
        p.symlink_to("/etc/hostname")


CLI_LINE = re.compile(r"^(papercut( [a-z]+)?: (error: |warning: )?\S.*|shard \d+/\d+: .*|catalogue: \d+ scenes? from .*)$")


def judge_option_lines(lines: list[str]) -> tuple[list[str], list[Problem]]:
    """The lines left for the scene oracle once argparse's usage and the CLI's one-line
    messages are taken out, and the problems among those taken out (a message on two lines)."""
    rest: list[str] = []
    problems: list[Problem] = []
    usage = False
    for line in lines:
        if line.startswith("usage: papercut"):
            usage = True
            continue
        if usage and line.startswith(" "):
            continue
        usage = False
        if TALLY.match(line):
            rest.append(line)
        elif CLI_LINE.match(line) and not re.match(r"^papercut: \d+ ", line):
            if "Traceback" in line or "Error:" in line.split(":", 2)[-1][:1]:
                problems.append(Problem("multiline", f"exception text in a message: {line[:100]!r}"))
        else:
            rest.append(line)
    return rest, problems


def run_option_case(ws: Workspace, case: OptionCase, plain_wall: float = 0.0) -> Result:
    """Set the case up, run it, judge it."""
    base = ws.root / "opt" / case.name
    shutil.rmtree(base, ignore_errors=True)
    base.mkdir(parents=True)
    out = base / "out"
    shard = base / "shard"
    (ws.root / "a-file-not-a-folder").write_text("x\n")
    if case.family == "catalogue":
        _corrupt(ws, case, shard, out)
    if case.setup == "timings":
        (ws.root / "timings.json").write_text(random.Random(case.name).choice(('{"warmup.yaml": "x"}', "[", "{}", '{"a": -1e309}')))
    subs = {"{work}": str(base), "{out}": str(out), "{shard}": str(shard)}
    args = []
    for arg in case.args:
        for k, v in subs.items():
            arg = arg.replace(k, v)
        args.append(arg)
    out_before = _tree(out) if out.is_dir() else None
    run = run_cli(args, ws.scenes, ws.env, OPTION_SECONDS)
    lines = [t for _, t in run.lines]
    problems = judge_code(run.code, run.timed_out, lines)
    rest, extra = judge_option_lines(lines)
    problems += extra
    problems += [p for p in judge_lines(rest, WARM_NAME, (ws.scenes / WARM_NAME).read_bytes(), "build") if p.category != "positionless" or "papercut:" not in p.detail]
    if run.code != 0 and out.is_dir() and _tree(out) != (out_before or {}) and case.family != "shard" and case.setup != "out is the shard":
        problems.append(Problem("written", f"{case.family}: exit {run.code} but wrote {sorted(_tree(out))[:5]}"))
    if case.family == "catalogue" and run.code == 0 and case.setup not in ("out is the shard", "manifest not JSON"):
        problems.append(Problem("exit", f"catalogue of a corrupt shard ({case.setup}) accepted"))
    if plain_wall and run.wall > plain_wall + NETWORK_SLACK:
        problems.append(Problem("slow refusal", f"{case.family}: {run.wall:.1f} s wall, a plain build {plain_wall:.1f} s"))
    data = " ".join(case.args).encode()
    fake = Case(case.seed, case.index, case.family, data, case.notes, False, case.name + ".txt")
    shutil.rmtree(base, ignore_errors=True)
    return Result(fake, "options", run.code, run.wall, run.rss_mb, list(dict.fromkeys(problems)), "\n".join(lines), " ".join(args))


def plain_build_wall(ws: Workspace) -> float:
    """The wall time of a plain build of the warm-up scene (the least of two)."""
    out = ws.root / "plain"
    walls = [run_cli(["build", WARM_NAME, "-o", str(out), "--no-cache", "--force", "-q"], ws.scenes, ws.env, OPTION_SECONDS).wall for _ in range(2)]
    shutil.rmtree(out, ignore_errors=True)
    return min(walls)
