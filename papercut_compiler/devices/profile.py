"""Device profiles: TOML data files beside this module, read into frozen dataclasses.

A device quirk (units, axis order, origin, terminators, what the firmware does) is data in a
profile, never a branch in an emitter (STYLE.md, after vpype's config files).
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass, field
from functools import cache
from pathlib import Path

PROFILE_DIR = Path(__file__).parent
FORMATS = ("hpgl", "gpgl", "svg", "dxf")
DEFAULT_FOR_FORMAT = {
    "hpgl": "generic-hpgl",
    "gpgl": "silhouette-gpgl",
    "svg": "laser-svg",
    "dxf": "laser-dxf",
}
"""The profile an emitter uses when the scene's machine speaks another format."""


@dataclass(frozen=True)
class Range:
    """A setting's default and the range the device accepts, in the device's own unit."""

    default: float
    min: float
    max: float
    mm_per_s: float = 1.0  # for speeds: device unit -> mm/s (the time estimate)

    def __contains__(self, value: float) -> bool:
        return self.min <= value <= self.max


@dataclass(frozen=True)
class Profile:
    """One device: how its job file is written and how it is driven."""

    name: str
    description: str
    format: str
    units_per_mm: float
    axis_order: str  # "xy" or "yx": which sheet coordinate a command gives first
    origin: str  # "lower-left" or "upper-left": where device (0, 0) is on the sheet
    roller_axis: str  # "x", "y" or "none": the sheet axis the rollers move
    cut_area: tuple[float, float]  # mm along the sheet's x and y
    line_ending: str  # written after each command (GPGL's ETX terminator lives here)
    flow_control: str  # "xonxoff", "rtscts", "escb" or "none"
    baud: int
    buffer_bytes: int  # what the device may hold unseen: how far a resume backs up
    firmware_blade_offset: bool
    firmware_overcut: bool
    blade_offset: float  # mm
    overcut: float  # mm
    travel_speed: float  # mm/s with the tool up
    send_speed: bool  # write speed/force commands in the job
    speed: Range
    force: Range
    tool: int = 1
    setup: tuple[str, ...] = ()
    trailer: tuple[str, ...] = ()
    stroke_width: float = 0.0254
    stroke_color: str = "#ff0000"
    layer: str = "CUT"
    source: str = field(default="", compare=False)


def _read(path: Path) -> Profile:
    data = tomllib.loads(path.read_text(encoding="utf-8"))
    data["speed"] = Range(**data["speed"])
    data["force"] = Range(**data["force"])
    data["cut_area"] = tuple(float(v) for v in data["cut_area"])
    for key in ("setup", "trailer"):
        data[key] = tuple(data.get(key, ()))
    profile = Profile(**data, source=str(path))
    if profile.name != path.stem:
        raise ValueError(f"{path}: profile name '{profile.name}' differs from its file name")
    if profile.format not in FORMATS:
        raise ValueError(f"{path}: unknown format '{profile.format}'")
    return profile


@cache
def profiles() -> dict[str, Profile]:
    """Every shipped profile by name, sorted."""
    return {p.stem: _read(p) for p in sorted(PROFILE_DIR.glob("*.toml"))}


def load_profile(name: str) -> Profile:
    """The profile called `name`; KeyError with the known names (and a suggestion) otherwise."""
    table = profiles()
    if name not in table:
        from ..errors import did_you_mean

        raise KeyError(
            f"unknown device profile '{name}'{did_you_mean(name, table)}; known: {', '.join(table)}"
        )
    return table[name]


def describe_profiles() -> list[str]:
    """One line per profile for `papercut devices`: name, format, units, cut area, description."""
    lines = []
    for p in profiles().values():
        w, h = p.cut_area
        area = f"{w:g} x {h:g} mm"
        units = f"{p.units_per_mm:g}/mm"
        lines.append(f"{p.name:<16} {p.format:<6} {units:<8} {area:<18} {p.description}")
    return lines
