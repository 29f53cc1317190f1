# yaml-language-server: $schema=../schemas/scene.schema.json
# Figure 7: paper-cut designs from geometric patterns, as a screen of four lattice windows.
# (a) an isohedral tiling with curved edges, in a round moon window;
# (b) ice-ray (冰裂纹, cracked ice) lattice, in a square window set on its corner;
# (c) turtle-back (龟背锦) hexagons, in a hexagonal window;
# (d) a Voronoi lattice of blue-noise sites relaxed by Lloyd's algorithm, in a begonia window.
# Each lattice is cut as holes inside its window, keeping a rim, so the sheet stays one piece.
version: 1
name: fig7_tilings
sheet: {width: 210mm, height: 210mm, margin: 8mm}
material: {min_bridge: 0.8mm, min_hole: 0.8mm}
outputs: [pdf, hpgl, svg]
nodes:
  panel: {kind: rectangle, size: [194, 194], corner_radius: 4}

  moon: {kind: circle, center: [55, 155], radius: 42}
  a:
    kind: tiling
    type: IH41
    edges: [[[0.3, 0.25]], [[0.3, 0.25]]]   # both J edges bow into one-sided arcs
    cell: 13mm
    line: 1.4mm
    border: 2.5mm
    clip: moon
    as: holes

  square: {kind: polygon, sides: 4, center: [155, 155], radius: 45}
  b: {kind: tiling, preset: ice-ray, cell: 12mm, line: 1.3mm, border: 2.5mm, clip: square, as: holes}

  hexagon: {kind: polygon, sides: 6, center: [55, 55], radius: 44, angle: 30}
  c: {kind: tiling, preset: turtle-shell, cell: 9mm, line: 1.6mm, border: 2.5mm, clip: hexagon, as: holes}

  petal_n: {kind: circle, center: [155, 71], radius: 19}
  petal_s: {kind: circle, center: [155, 39], radius: 19}
  petal_e: {kind: circle, center: [171, 55], radius: 19}
  petal_w: {kind: circle, center: [139, 55], radius: 19}
  heart: {kind: rectangle, center: [155, 55], size: [32, 32]}
  begonia: {kind: union, a: {kind: union, a: petal_n, b: petal_s}, b: {kind: union, a: {kind: union, a: petal_e, b: petal_w}, b: heart}}
  d: {kind: voronoi, sites: blue-noise, spacing: 8mm, relax: 3, seed: 7, line: 1.2mm, border: 2.5mm, clip: begonia, as: holes}

  windows: {kind: group, of: [a, b, c, d]}
design: {kind: intersect, a: panel, b: windows}
