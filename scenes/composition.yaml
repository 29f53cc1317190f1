# yaml-language-server: $schema=../schemas/scene.schema.json
# A composition of several shapes with the paper's operators: a window card. A frame and a
# lattice of bars hold a lotus medallion placed OVER them (its petals cut through the bars);
# four pierced stars are joined with UNION, then a crescent moon made with the unsafe
# difference (checked) and a cloud drawn as SVG path data.
version: 1
name: composition
sheet: {width: 180mm, height: 180mm, margin: 8mm}
material: {min_bridge: 0.8mm, min_hole: 1mm}
nodes:
  frame: {kind: frame, border: 6, corner_radius: 8}
  bars:
    kind: group
    of:
      - {kind: rectangle, size: [160, 4]}
      - {kind: rectangle, size: [4, 160]}
      - {kind: rectangle, size: [215, 4], angle: 45}
      - {kind: rectangle, size: [215, 4], angle: -45}
  lattice: {kind: union, a: frame, b: bars}
  lotus_disc: {kind: circle, radius: 46}
  petals:
    kind: group
    of:
      - {kind: ellipse, center: [90, 117], radii: [6, 14], as: holes}
      - {kind: ellipse, center: [90, 63], radii: [6, 14], as: holes}
      - {kind: ellipse, center: [117, 90], radii: [14, 6], as: holes}
      - {kind: ellipse, center: [63, 90], radii: [14, 6], as: holes}
      - {kind: ellipse, center: [109.1, 109.1], radii: [6, 14], angle: -45, as: holes}
      - {kind: ellipse, center: [70.9, 70.9], radii: [6, 14], angle: -45, as: holes}
      - {kind: ellipse, center: [109.1, 70.9], radii: [6, 14], angle: 45, as: holes}
      - {kind: ellipse, center: [70.9, 109.1], radii: [6, 14], angle: 45, as: holes}
      - {kind: star, radius: 12, ratio: 0.45, points: 8, as: holes}
  lotus: {kind: intersect, a: lotus_disc, b: petals}
  card: {kind: over, a: lotus, b: lattice}
  star_holes:
    kind: group
    of:
      - {kind: circle, center: [38, 38], radius: 4, as: holes}
      - {kind: circle, center: [142, 38], radius: 4, as: holes}
      - {kind: circle, center: [38, 142], radius: 4, as: holes}
      - {kind: circle, center: [142, 142], radius: 4, as: holes}
  stars_paper:
    kind: group
    of:
      - {kind: star, center: [38, 38], radius: 17, points: 6, ratio: 0.55}
      - {kind: star, center: [142, 38], radius: 17, points: 6, ratio: 0.55}
      - {kind: star, center: [38, 142], radius: 17, points: 6, ratio: 0.55}
      - {kind: star, center: [142, 142], radius: 17, points: 6, ratio: 0.55}
  with_stars_paper: {kind: union, a: card, b: stars_paper}
  with_stars: {kind: intersect, a: with_stars_paper, b: star_holes}
  moon_disc: {kind: circle, center: [99, 152], radius: 11}
  moon_bite: {kind: circle, center: [104, 156], radius: 9}
  moon: {kind: difference, a: moon_disc, b: moon_bite}
  with_moon: {kind: union, a: with_stars, b: moon}
  cloud:
    kind: path
    at: [106, 15]
    d: >-
      M 0 0 C 0 6 7 8 10 5 C 13 11 22 11 24 5 C 30 7 32 0 27 -2 L 2 -2 C -1 -2 -1 -1 0 0 Z
design: {kind: union, a: with_moon, b: cloud}
