# yaml-language-server: $schema=../schemas/scene.schema.json
# Figure 11 of the paper: XOR. The overlap of two shapes is cut away, and the edges of one
# of them are kept as thickened lines so that the paper stays in one piece. Left: the edges
# of B (the star) are thickened; right: the edges of A (the disc).
version: 1
name: xor
sheet: {width: 240mm, height: 130mm, margin: 6mm}
nodes:
  disc: {kind: circle, center: [50, 65], radius: 38}
  star: {kind: star, center: [80, 65], radius: 42, ratio: 0.5, points: 5, angle: 18}
  thicken_b: {kind: xor, a: disc, b: star, thicken: b, width: 4mm}
  thicken_a: {kind: xor, a: disc, b: star, thicken: a, width: 4mm}
  left: {kind: translate, of: thicken_b, by: [0, 0]}
  right: {kind: translate, of: thicken_a, by: [110, 0]}
  bridge: {kind: rectangle, center: [117, 65], size: [40, 4]}
  both: {kind: union, a: left, b: bridge}
design: {kind: union, a: both, b: right}
