"""cli.run raises the garbage collector's thresholds before the command runs (imports and
pydantic's schema building otherwise pay for about 180 collections in a cold build)."""

from __future__ import annotations

import gc

from papercut_compiler import cli


def test_run_raises_the_thresholds_before_main(monkeypatch) -> None:
    seen = []
    monkeypatch.setattr(cli, "main", lambda: seen.append(gc.get_threshold()) or 0)
    before = gc.get_threshold()
    try:
        assert cli.run() == 0
    finally:
        gc.unfreeze()
        gc.set_threshold(*before)
    assert seen == [cli.GC_THRESHOLD]
    assert cli.GC_THRESHOLD[0] > before[0]
