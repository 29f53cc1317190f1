# yaml-language-server: $schema=../schemas/scene.schema.json
# Figure 12: a composition built from primitive designs with the paper's operators and XOR.
# The source designs: a teapot (body, spout, handle, lid and knob as path data, a flower,
# beads and ruyi clouds cut into it), a cup on its saucer (used twice, once mirrored), and a
# screen (a frame holding a cracked-ice lattice window above a table with clouds cut along it;
# between them the wall is left open, so the cups stand out against it).
# Two cups are added to the teapot with XOR: where a cup overlaps the teapot the paper is cut
# away and the teapot's outline stays as a line across it (thicken: b), so both shapes show
# (Figure 11); where it stands clear of the teapot it is paper. The tea set is then placed OVER
# the screen: its holes (the pattern, the handle's loop, the cut overlaps) cut through the
# lattice, so the screen is seen only around it. `repair` fills the few slivers left where a
# lattice bar meets the teapot's outline at a grazing angle (reported in the JSON).
version: 1
name: fig12_teapot
sheet: {width: 260mm, height: 180mm, margin: 8mm}
material: {min_bridge: 0.8mm, min_hole: 0.8mm, repair: true}
nodes:
  # --- the teapot, drawn about its foot at (100, 100), y up -------------------------------------
  body:
    kind: path
    at: [100, 100]
    d: >-
      M -20 0 L 20 0 C 34 4 40 18 36 30 C 33 40 20 46 0 46
      C -20 46 -33 40 -36 30 C -40 18 -34 4 -20 0 Z
  foot: {kind: points, points: [[74, 95], [126, 95], [130, 103], [70, 103]]}
  spout:
    kind: path
    at: [100, 100]
    d: "M 30 7 C 48 9 58 30 67 47 L 61 49 C 55 38 46 30 35 29 Z"
  handle:
    kind: path
    at: [100, 100]
    d: "M -33 40 C -54 44 -56 18 -32 15 L -34 19.5 C -47 22 -47 36 -34 34 Z"
  lid:
    kind: path
    at: [100, 100]
    d: >-
      M -15.5 44 L 15.5 44 C 17 44 17 48 15.5 48 L 13 48 C 11.5 54.5 4 54 2.5 54
      C 4.5 56 5 61 0 61 C -5 61 -4.5 56 -2.5 54 C -4 54 -11.5 54.5 -13 48
      L -15.5 48 C -17 48 -17 44 -15.5 44 Z
  teapot_paper: {kind: group, of: [body, foot, spout, handle, lid]}
  petal: {kind: ellipse, center: [100, 131.5], radii: [2, 5], as: holes}
  flower: {kind: rosette, of: petal, order: 8, symmetry: cyclic, center: [100, 122]}
  eye: {kind: circle, center: [100, 122], radius: 1.8, as: holes}
  bead: {kind: circle, center: [100, 138.5], radius: 1.3, as: holes}
  beads: {kind: rosette, of: bead, order: 20, symmetry: cyclic, center: [100, 122]}
  clouds:
    kind: motifs
    motif: cloud
    min_width: 0.8mm
    size: 6mm
    count: 1
    at: [100, 100]
    stroke: "M -34 24 L -20 24  M 20 24 L 34 24"
  lid_dots:
    kind: group
    of:
      - {kind: circle, center: [91, 150], radius: 1.2, as: holes}
      - {kind: circle, center: [97, 151.5], radius: 1.2, as: holes}
      - {kind: circle, center: [103, 151.5], radius: 1.2, as: holes}
      - {kind: circle, center: [109, 150], radius: 1.2, as: holes}
  spout_dots:
    kind: group
    of:
      - {kind: circle, center: [145, 119], radius: 1.3, as: holes}
      - {kind: circle, center: [151, 129], radius: 1.2, as: holes}
      - {kind: circle, center: [157.5, 138], radius: 1.0, as: holes}
  teapot_holes: {kind: group, of: [flower, eye, beads, clouds, lid_dots, spout_dots]}
  teapot_local: {kind: intersect, a: teapot_paper, b: teapot_holes}
  teapot:
    kind: translate
    by: [30, -48.75]
    of: {kind: scale, factor: 1.45, about: [100, 100], of: teapot_local}

  # --- a cup on its saucer, about the saucer's centre (100, 100) ----------------------------
  cup_bowl: {kind: path, at: [100, 100], d: "M -10 1 L 10 1 C 13 8 14 15 14 22 L -14 22 C -14 15 -13 8 -10 1 Z"}
  cup_handle: {kind: path, at: [100, 100], d: "M 12 18 C 22 19 22 7 11 6 L 11.5 9 C 18 10 18 16 12.5 15 Z"}
  saucer: {kind: path, at: [100, 100], d: "M -12 -1 L 12 -1 L 16 2 C 16.8 2.6 16.4 3 15.5 3 L -15.5 3 C -16.4 3 -16.8 2.6 -16 2 Z"}
  cup:
    kind: scale
    factor: 1.1
    about: [100, 100]
    of: {kind: group, of: [cup_bowl, cup_handle, saucer]}
  cup_left: {kind: translate, by: [-16, -54.4], of: {kind: mirror, axis: x, about: [100, 100], of: cup}}
  cup_right: {kind: translate, by: [66, -54.4], of: cup}

  # --- the screen: a lattice window in its frame, above a table ------------------------------
  frame: {kind: frame, border: 7, corner_radius: 6}
  window: {kind: rectangle, center: [130, 121.5], size: [232, 89]}
  lattice: {kind: tiling, preset: ice-ray, cell: 11mm, line: 1.8mm, border: 3mm, clip: window}
  table_top: {kind: rectangle, center: [130, 29.5], size: [232, 31]}
  table_clouds:
    kind: motifs
    motif: cloud
    min_width: 0.8mm
    size: 10mm
    spacing: 30mm
    stroke: "M 22 28 L 238 28"
  table: {kind: intersect, a: table_top, b: table_clouds}
  screen: {kind: union, a: {kind: union, a: frame, b: lattice}, b: table}

  # --- the composition: cups added to the teapot with XOR, all placed OVER the screen ------
  cups: {kind: group, of: [cup_left, cup_right]}
  tea_set: {kind: xor, a: cups, b: teapot, thicken: b, width: 1.6mm}
design: {kind: over, a: tea_set, b: screen}
