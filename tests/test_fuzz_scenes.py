"""The scene fuzzer in the suite: a bounded seeded slice of generated bad scenes, and every case
that ever failed (tests/fuzz_corpus/), each judged by the same oracle through the real CLI.

The oracle (tests/fuzz/oracle.py): exit 0, 1 or 2; each error one line `file:line:col: ...`
inside the file, then only the source line, a caret and notes; no traceback; nothing written
after a non-zero exit; no run past its time limit or over a 2 GB address space; a cached
build (cold, then warm into another folder) equal to a `--no-cache` one, byte for byte. The
time and memory of refusals are measured by bench/fuzz.py, not asserted here.

A corpus file says what it runs and what failed in comment lines: `# fuzz-command: check` or
`build`, `# fuzz-failed: ...`, and, while the bug is open, `# fuzz-xfail: ...` (a strict xfail:
the test fails as soon as the bug is fixed, so that the mark is removed) and
`# fuzz-signature: ...`, the problem as the oracle names it. The slice fails on any problem
whose signature is not one of those open ones.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from fuzz.campaign import Workspace, build_case, check_one, run_campaign
from fuzz.layered import make_layered_case
from fuzz.mutate import Case, make_case
from fuzz.options import make_option_case, run_option_case
from fuzz.oracle import judge_lines

CORPUS = Path(__file__).resolve().parent / "fuzz_corpus"
ROOT_BASES = Path(__file__).resolve().parent / "fuzz" / "bases"
SLICE_SEED = 20261218
SLICE_CHECKS = 300
SLICE_BUILDS = 30
LAYERED_CHECKS = 120
LAYERED_BUILDS = 3
OPTION_CASES = 6


def corpus_meta(path: Path) -> dict[str, list[str]]:
    """The `# fuzz-KEY: value` lines of a corpus file (anywhere in it: a case about the first
    bytes of a file keeps them at its end)."""
    meta: dict[str, list[str]] = {}
    for raw in path.read_bytes().split(b"\n"):
        line = raw.decode("utf-8", "replace").strip()
        if line.startswith("# fuzz-") and ":" in line:
            key, _, value = line[len("# fuzz-") :].partition(":")
            meta.setdefault(key.strip(), []).append(value.strip())
    return meta


def _corpus_params():
    for path in sorted(CORPUS.glob("*.yaml")):
        meta = corpus_meta(path)
        marks = [pytest.mark.xfail(strict=True, reason=meta["xfail"][0])] if "xfail" in meta else []
        yield pytest.param(path, id=path.stem, marks=marks)


def open_signatures() -> set[str]:
    """The problems of corpus cases still marked xfail: known, routed, not yet fixed."""
    out: set[str] = set()
    for path in CORPUS.glob("*.yaml"):
        meta = corpus_meta(path)
        if "xfail" in meta:
            out.update(meta.get("signature", []))
    return out


@pytest.fixture(scope="module")
def workspace(tmp_path_factory) -> Workspace:
    return Workspace(tmp_path_factory.mktemp("fuzz"), timed=False)


def test_corpus_is_described():
    """Every corpus case says what it runs and what failed; every open one, its signature."""
    paths = sorted(CORPUS.glob("*.yaml"))
    assert paths
    for path in paths:
        meta = corpus_meta(path)
        assert meta.get("command") in (["check"], ["build"]), path.name
        assert meta.get("failed"), path.name
        if "xfail" in meta:
            assert meta.get("signature"), path.name


@pytest.mark.parametrize("path", list(_corpus_params()))
def test_corpus_case(workspace: Workspace, path: Path):
    command = corpus_meta(path)["command"][0]
    case = Case(0, 0, f"tests/fuzz_corpus/{path.name}", path.read_bytes(), [], command == "build", path.name)
    result = (build_case if command == "build" else check_one)(workspace, case)
    assert not result.problems, f"exit {result.code}: {[p.signature() for p in result.problems]}\n{result.output[-3000:]}"


def test_fuzz_slice(workspace: Workspace):
    """300 generated check cases (batched) and 30 build cases of one fixed seed: no problem
    outside the open ones."""
    summary = run_campaign(SLICE_SEED, SLICE_CHECKS, SLICE_BUILDS, workspace, jobs=2)
    assert len(summary.of("check")) == SLICE_CHECKS and len(summary.of("build")) == SLICE_BUILDS
    known = open_signatures()
    new = [r for r in summary.failures if any(p.signature() not in known for p in r.problems)]
    lines = [
        f"{r.case.name} (seed {r.case.seed}, index {r.case.index}, {r.command}, {r.case.base}, "
        f"{r.case.mutations}): exit {r.code}, {[p.signature() for p in r.problems]}"
        for r in new[:20]
    ]
    assert not new, f"{len(new)} cases fail in new ways (rerun: python bench/fuzz.py --seed {SLICE_SEED} --only INDEX):\n" + "\n".join(lines)


def _new_failures(summary) -> list[str]:
    known = open_signatures()
    new = [r for r in summary.failures if any(p.signature() not in known for p in r.problems)]
    return [
        f"{r.case.name} (seed {r.case.seed}, index {r.case.index}, {r.command}, {r.case.base}, "
        f"{r.case.mutations}): exit {r.code}, {[p.signature() for p in r.problems]}"
        for r in new[:20]
    ]


def test_layered_slice(workspace: Workspace):
    """120 generated layered and bridged check cases and 3 build cases of the slice's seed
    (tests/fuzz/layered.py): no problem outside the open ones."""
    summary = run_campaign(SLICE_SEED, LAYERED_CHECKS, LAYERED_BUILDS, workspace, jobs=2, make=make_layered_case)
    assert len(summary.of("check")) == LAYERED_CHECKS and len(summary.of("build")) == LAYERED_BUILDS
    new = _new_failures(summary)
    assert not new, f"{len(new)} cases fail (rerun: python bench/fuzz.py --mode layered --seed {SLICE_SEED} --only INDEX):\n" + "\n".join(new)


def test_option_slice(workspace: Workspace):
    """Six hostile command lines of the slice's seed (tests/fuzz/options.py: --cache URLs,
    --shard, catalogues of corrupt shard folders): exit 0, 1 or 2 with one-line messages."""
    results = [run_option_case(workspace, make_option_case(SLICE_SEED, i)) for i in range(OPTION_CASES)]
    assert {make_option_case(SLICE_SEED, i).family for i in range(OPTION_CASES)} >= {"cache", "catalogue"}
    bad = [f"{r.args}: exit {r.code} {[p.signature() for p in r.problems]}\n{r.output[-800:]}" for r in results if r.failed]
    assert not bad, "\n".join(bad)


def test_cases_are_reproducible():
    """A case is a function of (seed, index): the same bytes twice, others for other pairs."""
    first = [make_case(7, i).data for i in range(40)] + [make_case(7, i, build=True).data for i in range(10)]
    again = [make_case(7, i).data for i in range(40)] + [make_case(7, i, build=True).data for i in range(10)]
    assert first == again
    assert len(set(first)) > 40
    layered = [make_layered_case(7, i).data for i in range(30)]
    assert layered == [make_layered_case(7, i).data for i in range(30)]
    assert len(set(layered)) > 25
    assert sum(b"layers:" in d for d in layered) > 10
    assert [make_option_case(7, i).args for i in range(20)] == [make_option_case(7, i).args for i in range(20)]


def test_oracle_accepts_the_cli_shape_and_nothing_else():
    data = b"version: 1\nname: r\ndesign: {kind: circle, radius: x}\n"
    good = [
        "s.yaml:3:31: error: radius: 'x' is not a length",
        "    design: {kind: circle, radius: x}",
        "                                  ^",
        "    note: write e.g. 10mm",
        "1 error",
    ]
    assert judge_lines(good, "s.yaml", data, "check") == []
    assert [p.category for p in judge_lines(good[:2] + ["  ^"] + good[3:], "s.yaml", data, "check")] == ["multiline"]
    two_lines = [good[0], '  in "<unicode string>", position 40', *good[1:]]
    assert [p.category for p in judge_lines(two_lines, "s.yaml", data, "check")] == ["multiline"]
    outside = ["s.yaml:9:1: error: invalid YAML", "1 error"]
    assert [p.category for p in judge_lines(outside, "s.yaml", data, "check")] == ["positionless"]
    raw = ["s.yaml:3:9: error: unknown key '\x1b[31m'", *good[1:2], "        ^", "1 error"]
    assert "control" in [p.category for p in judge_lines(raw, "s.yaml", data, "check")]
    trace = ["Traceback (most recent call last):", '  File "/x/papercut_compiler/units.py", line 3, in parse_length',
             "OverflowError: int too large", "papercut: internal error (this is a bug)"]  # fmt: skip
    assert [p.signature() for p in judge_lines(trace, "s.yaml", data, "check")] == [
        "internal: OverflowError in units.py:parse_length"
    ]


def test_a_bridge_narrower_than_the_floor_is_a_scene_error(workspace: Workspace):
    """A bridge of 1e-9 mm (a layered-fuzz case) was answered after seconds of CPU as a design
    that cannot be bridged; it is a positioned scene error at `width` before any geometry."""
    data = (ROOT_BASES / "bridge_islands.yaml").read_bytes().replace(b"width: 1.2mm", b"width: 1e-9")
    result = check_one(workspace, Case(0, 0, "bridge_islands.yaml", data, [], False, "bridge_width_floor.yaml"))
    assert result.code == 2 and not result.problems, result.output
    assert "width: input should be greater than or equal to 0.01" in result.output
