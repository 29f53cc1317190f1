# yaml-language-server: $schema=../schemas/scene.schema.json
# Figure 11 as an ornament: XOR lets shapes share the same space with the edges of both
# discernible. Seven equal discs (one at the centre, six round it through its centre: the
# "seed of life") are combined one after another with XOR, so a region is paper where an odd
# number of discs cover it and cut where an even number do; each step thickens the new disc's
# edges (thicken: b) so that the lenses, which would otherwise meet only at points, hold
# together (the paper's Figure 11 b, c). A last XOR with a larger disc turns the whole flower
# inside out and gives it a rim; that step thickens the flower's edges instead (thicken: a,
# Figure 11 d), because thickening the rim's edge would leave the lenses floating. A small
# disc of paper at the centre holds the six tips that meet there, too fine to cut; the rim is
# pierced with beads and scalloped, as round paper-cuts are.
version: 1
name: fig11_xor
sheet: {width: 200mm, height: 200mm, margin: 10mm}
material: {min_bridge: 0.8mm, min_hole: 0.8mm}
nodes:
  centre: {kind: circle, center: [100, 100], radius: 32}
  d1: {kind: circle, center: [100, 132], radius: 32}
  d2: {kind: rotate, of: d1, angle: 60, about: [100, 100]}
  d3: {kind: rotate, of: d1, angle: 120, about: [100, 100]}
  d4: {kind: rotate, of: d1, angle: 180, about: [100, 100]}
  d5: {kind: rotate, of: d1, angle: 240, about: [100, 100]}
  d6: {kind: rotate, of: d1, angle: 300, about: [100, 100]}
  x1: {kind: xor, a: centre, b: d1, thicken: b, width: 1.6mm}
  x2: {kind: xor, a: x1, b: d2, thicken: b, width: 1.6mm}
  x3: {kind: xor, a: x2, b: d3, thicken: b, width: 1.6mm}
  x4: {kind: xor, a: x3, b: d4, thicken: b, width: 1.6mm}
  x5: {kind: xor, a: x4, b: d5, thicken: b, width: 1.6mm}
  seed: {kind: xor, a: x5, b: d6, thicken: b, width: 1.6mm}
  rim: {kind: circle, center: [100, 100], radius: 76}
  inside_out: {kind: xor, a: seed, b: rim, thicken: a, width: 1.6mm}
  eye: {kind: circle, center: [100, 100], radius: 6}  # where the six lenses' tips meet
  flower: {kind: union, a: inside_out, b: eye}
  bead: {kind: circle, center: [100, 170.5], radius: 2.2, as: holes}
  beads: {kind: rosette, of: bead, order: 30, symmetry: cyclic, center: [100, 100]}
  beaded: {kind: intersect, a: flower, b: beads}
  lobe: {kind: circle, center: [100, 176], radius: 4}
  scallops: {kind: rosette, of: lobe, order: 36, symmetry: cyclic, center: [100, 100]}
design: {kind: union, a: beaded, b: scallops}
