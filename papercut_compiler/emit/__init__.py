"""Emitters: one module per output format, each `emit(job: Job) -> bytes` (see registry.EMITTERS)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from ..cutplan import CutPlan
    from ..regions import Region


@dataclass(frozen=True, eq=False)
class Job:
    """Everything an emitter may write from: the checked design and its cut plan."""

    name: str
    region: Region
    plan: CutPlan
    sheet: tuple[float, float]
    machine: Any  # the scene's machine settings (devices.settings.Machine)
    extra: dict = field(default_factory=dict)
