# yaml-language-server: $schema=../schemas/scene.schema.json
# Figure 15 (right): the character 福 "Fu" (good fortune) embedded in a geometric pattern. No
# font bundled with a Python package here has CJK glyphs, so the character is written as its
# brush strokes in path data (a 100-unit box, y up), each stroke thickened by a `band` or
# `brush` motif stretched along it. Its pieces (the dots, the radical, the parts of 畐) are
# held by a lattice of diagonal bars in a square window, as in Chinese window-flowers; round
# the window a ring of petals, four ruyi clouds and a sawtooth rim are cut from the disc.
version: 1
name: fig15_fu
sheet: {width: 200mm, height: 200mm, margin: 6mm}
material: {min_bridge: 0.8mm, min_hole: 0.8mm}
nodes:
  disc: {kind: circle, radius: 88}
  window: {kind: rectangle, size: [84.85, 84.85], as: holes}  # its edges run through lattice crossings
  petals:
    kind: motifs
    motif: petal
    min_width: 0.8mm
    size: 10mm
    count: 32
    stroke: "M 172 100 A 72 72 0 1 1 28 100 A 72 72 0 1 1 172 100 Z"
  rim:
    kind: motifs
    motif: sawtooth
    min_width: 0.8mm
    size: 5mm
    spacing: 4.2mm
    stroke: "M 182.5 100 A 82.5 82.5 0 1 1 17.5 100 A 82.5 82.5 0 1 1 182.5 100 Z"
  clouds:
    kind: motifs
    motif: cloud
    min_width: 0.8mm
    size: 10mm
    count: 1
    stroke: >-
      M 88 156 L 112 156  M 44 88 L 44 112
      M 112 44 L 88 44  M 156 112 L 156 88
  holes: {kind: group, of: [window, petals, rim, clouds]}
  carved: {kind: intersect, a: disc, b: holes}
  lattice:
    kind: motifs
    as: paper
    motif: band
    fit: stretch
    size: 1.6mm
    stroke: >-
      M 53.0 62.1 L 62.1 53.0 M 53.0 137.9 L 62.1 147.0 M 53.0 76.3 L 76.3 53.0
      M 53.0 123.7 L 76.3 147.0 M 53.0 90.4 L 90.4 53.0 M 53.0 109.6 L 90.4 147.0
      M 53.0 104.6 L 104.6 53.0 M 53.0 95.4 L 104.6 147.0 M 53.0 118.7 L 118.7 53.0
      M 53.0 81.3 L 118.7 147.0 M 53.0 132.9 L 132.9 53.0 M 53.0 67.1 L 132.9 147.0
      M 53.0 147.0 L 147.0 53.0 M 53.0 53.0 L 147.0 147.0 M 67.1 147.0 L 147.0 67.1
      M 67.1 53.0 L 147.0 132.9 M 81.3 147.0 L 147.0 81.3 M 81.3 53.0 L 147.0 118.7
      M 95.4 147.0 L 147.0 95.4 M 95.4 53.0 L 147.0 104.6 M 109.6 147.0 L 147.0 109.6
      M 109.6 53.0 L 147.0 90.4 M 123.7 147.0 L 147.0 123.7 M 123.7 53.0 L 147.0 76.3
      M 137.9 147.0 L 147.0 137.9 M 137.9 53.0 L 147.0 62.1
  window_lattice: {kind: union, a: carved, b: lattice}
  # 福: the radical 礻 (dot, horizontal-and-falling stroke, vertical, dot) and 畐 (a horizontal,
  # the small box 口, the field 田). The strokes are drawn on the lattice's own grid (one unit
  # is half a cell, 7.07 mm, from the centre): horizontals and verticals run through rows of
  # crossings and the falling strokes lie on bars, so no sliver of a hole is left between a
  # bar and a stroke. The dots taper (brush); the other strokes are bands.
  fu_brush:
    kind: motifs
    as: paper
    motif: brush
    fit: stretch
    size: 8mm
    scale: 7.0711
    at: [100, 100]
    stroke: "M -3.7 5.7 L -2.3 4.3  M -2.2 0.2 L -0.8 -1.2"
  fu_bands:
    kind: motifs
    as: paper
    motif: band
    fit: stretch
    size: 6mm
    scale: 7.0711
    at: [100, 100]
    stroke: >-
      M -5 3 L -1 3 L -5 -1  M -3 1 L -3 -5.4  M 0.5 5 L 5.5 5
      M 1.2 3 L 4.8 3 L 4.8 1 L 1.2 1 Z  M 1 -1 L 5 -1 L 5 -5 L 1 -5 Z  M 3 -1 L 3 -5  M 1 -3 L 5 -3
  fu: {kind: group, of: [fu_brush, fu_bands]}
design: {kind: union, a: window_lattice, b: fu}
