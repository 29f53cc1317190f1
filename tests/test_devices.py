"""Device profiles as data, the scene's machine settings, and the drag-knife tool paths."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from pydantic import ValidationError

from papercut_compiler.cutplan import Cut
from papercut_compiler.devices.knife import knife_passes, to_device
from papercut_compiler.devices.profile import describe_profiles, load_profile, profiles
from papercut_compiler.devices.settings import Machine

SHIPPED = ["generic-hpgl", "laser-dxf", "laser-svg", "roland-camm1", "silhouette-gpgl"]


def test_shipped_profiles_load_with_their_facts():
    assert sorted(profiles()) == SHIPPED
    assert load_profile("generic-hpgl").units_per_mm == 40
    gpgl = load_profile("silhouette-gpgl")
    assert (gpgl.units_per_mm, gpgl.axis_order, gpgl.origin, gpgl.line_ending) == (
        20,
        "yx",
        "upper-left",
        "\x03",
    )
    assert gpgl.setup[0] == "\x1b\x04" and gpgl.trailer[-1] == "TB50,0"
    assert load_profile("laser-dxf").format == "dxf"
    assert load_profile("laser-svg").format == "svg"
    lines = describe_profiles()
    assert len(lines) == len(SHIPPED)
    assert all(line.split()[0] in SHIPPED for line in lines)


def test_profiles_are_frozen():
    with pytest.raises(AttributeError):
        load_profile("generic-hpgl").units_per_mm = 10  # type: ignore[misc]


def test_machine_rejects_unknown_profile_with_suggestion():
    with pytest.raises(ValidationError, match="did you mean 'roland-camm1'"):
        Machine(profile="roland-cam1")


def test_machine_rejects_out_of_range_speed_and_unknown_keys():
    with pytest.raises(ValidationError, match="speed 99 is outside silhouette-gpgl's range 1..10"):
        Machine(profile="silhouette-gpgl", speed=99)
    with pytest.raises(ValidationError):
        Machine(spede=3)
    with pytest.raises(ValidationError):
        Machine(passes=9)


def test_settings_never_compensate_twice():
    soft = Machine(profile="generic-hpgl", blade_offset="0.3mm").settings()
    assert (soft.blade_offset, soft.firmware_offset) == (0.3, 0.0)
    firm = Machine(profile="silhouette-gpgl", blade_offset=0.5).settings()
    assert (firm.blade_offset, firm.firmware_offset) == (0.0, 0.5)
    laser = Machine(profile="laser-dxf").settings()
    assert laser.overcut == 0 and laser.blade_offset == 0


def test_settings_for_another_format_use_that_formats_profile():
    s = Machine(profile="silhouette-gpgl", passes=3).settings("hpgl")
    assert s.profile.name == "generic-hpgl" and s.passes == 3


def _length(path: np.ndarray) -> float:
    return float(np.hypot(*np.diff(path, axis=0).T).sum())


SQUARE = np.array([[0, 0], [10, 0], [10, 10], [0, 10]], dtype=float)


def test_overcut_continues_past_the_start_by_its_length():
    s = Machine(overcut="1.5mm", blade_offset=0).settings()
    (path,) = knife_passes(Cut(SQUARE), s)
    assert _length(path) == pytest.approx(40 + 1.5)
    assert path[-1].tolist() == [1.5, 0.0]


def test_overcut_longer_than_a_side_follows_the_corner():
    s = Machine(overcut=12, blade_offset=0).settings()
    (path,) = knife_passes(Cut(SQUARE), s)
    assert _length(path) == pytest.approx(52)
    assert path[-1].tolist() == [10.0, 2.0]


def test_blade_offset_corner_loops_keep_the_pivot_r_ahead():
    r = 0.25
    s = Machine(overcut=0, blade_offset=r).settings()
    (path,) = knife_passes(Cut(SQUARE), s)
    # The pivot starts r ahead of the tip along the first side and never strays beyond r...
    from shapely.geometry import LinearRing, Point

    assert path[0].tolist() == [r, 0.0]
    ring = LinearRing(SQUARE)
    assert max(ring.distance(Point(p)) for p in path) <= r + 1e-9
    # ...and each of the three corners inside the walk gets an arc of radius r about it.
    for corner in SQUARE[1:]:
        near = np.hypot(*(path - corner).T)
        assert np.sum(np.isclose(near, r)) >= 3


def test_no_corner_loops_on_gentle_turns():
    circle = (
        np.column_stack(
            [
                np.cos(np.linspace(0, 2 * np.pi, 72, endpoint=False)),
                np.sin(np.linspace(0, 2 * np.pi, 72, endpoint=False)),
            ]
        )
        * 20
    )
    s = Machine(overcut=0, blade_offset=0.25).settings()
    (path,) = knife_passes(Cut(circle), s)
    assert len(path) == 73  # one pivot point per vertex, no arcs: 5 degree turns


def test_multipass_alternates_direction():
    s = Machine(overcut=0, blade_offset=0, passes=3, reverse_passes=True).settings()
    a, b, c = knife_passes(Cut(SQUARE), s)
    assert np.array_equal(b, a[::-1]) and np.array_equal(c, a)


def test_to_device_axes_and_origin():
    pts = np.array([[10.0, 5.0], [0.0, 80.0]])
    assert to_device(pts, Machine().settings(), (100, 80)).tolist() == [[400, 200], [0, 3200]]
    g = Machine(profile="silhouette-gpgl").settings()
    assert to_device(pts, g, (100, 80)).tolist() == [[1500, 200], [0, 0]]


@settings(derandomize=True, max_examples=40, deadline=None)
@given(
    st.integers(3, 24),
    st.floats(0.0, 30.0),
    st.integers(1, 4),
    st.booleans(),
)
def test_knife_path_lengths_on_random_polygons(n, overcut, passes, reverse):
    rng = np.random.default_rng(n)
    angles = np.sort(rng.uniform(0, 2 * np.pi, n))
    ring = np.column_stack([np.cos(angles), np.sin(angles)]) * 10 + 50
    ring = ring[np.r_[True, np.any(np.abs(np.diff(ring, axis=0)) > 1e-6, axis=1)]]
    perimeter = _length(np.vstack([ring, ring[:1]]))
    s = Machine(overcut=overcut, blade_offset=0, passes=passes, reverse_passes=reverse).settings()
    paths = knife_passes(Cut(ring), s)
    assert len(paths) == passes
    for k, path in enumerate(paths):
        # an overcut longer than the path itself stops after one more lap
        assert _length(path) == pytest.approx(
            perimeter + min(overcut, perimeter), rel=1e-9, abs=1e-9
        )
        start = ring[0]
        assert np.allclose(path[-1 if (reverse and k % 2) else 0], start)
