"""Tiling presets from Chinese lattice-work (Figure 7 b, c), each one isohedral type with its
parameters. Plain data, so the schema can list the names without importing tactile."""

from __future__ import annotations

PRESETS: dict[str, dict] = {
    # 冰裂纹, "cracked ice": irregular hexagons, as ice breaks on a pond (IH07's three-fold
    # hexagons pulled off-centre by both parameters).
    "ice-ray": {"type": "IH07", "params": [0.45, 0.32], "rotation": 12.0},
    # 龟背锦, "turtle back": the honeycomb of equal hexagons (IH01 at its defaults).
    "turtle-shell": {"type": "IH01", "params": [0.122, 0.5, 0.143, 0.625], "rotation": 0.0},
    # 方胜/波纹-like ripples: IH73 squares whose U edges are arcs, turning in a pinwheel.
    "ripple": {"type": "IH73", "edges": [[[0.2, 0.35]]], "rotation": 45.0},
}
"""Preset name -> the tiling fields it sets (a field given in the scene wins)."""
