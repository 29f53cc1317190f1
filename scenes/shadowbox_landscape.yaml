# yaml-language-server: $schema=../schemas/scene.schema.json
# A shadow box of six layers, front to back: a dark frame with grass (flame motifs) along its
# sill, pines on a near slope, a flight of birds hung from the frame on bridges like a mobile,
# rolling hills whose fields are an ice-ray lattice, far hills, and the night sky, a panel with
# the moon and the stars cut out of it so the light behind shines through them. Every layer is
# one piece of card that keeps the same frame, so the stack is held at its edge, and carries
# the same four registration holes; spacer frames go in the gaps. The front layer repairs the
# specks its grass leaves; the far hills show through a few notches of the grass too narrow to
# read (the one warning).
version: 1
name: shadowbox landscape
sheet: {width: 240mm, height: 180mm, margin: 8mm}
material: {min_bridge: 0.8mm, min_hole: 0.8mm, min_web: 0.6mm}
outputs: [pdf, svg, lightbox]
nodes:
  frame: {kind: frame, border: 12, corner_radius: 2}
  inside: {kind: rectangle, center: [120, 90], size: [224, 164], corner_radius: 2}
  # 1: the frame and the grass along the sill
  sill: {kind: rectangle, center: [120, 19], size: [224, 22]}
  grass:
    kind: motifs
    motif: fire
    as: paper
    size: 20mm
    spacing: 11mm
    size_jitter: 0.25
    seed: 11
    min_width: 0.8mm
    stroke: "M 16 31 L 224 31"
  front: {kind: union, a: frame, b: {kind: union, a: {kind: intersect, a: inside, b: sill}, b: grass}}
  # 2: pines on a near slope, at the right
  slope: {kind: ellipse, center: [190, 8], radii: [90, 42]}
  pine1: {kind: points, points: [[155, 36], [165, 36], [162, 58], [170, 58], [160, 84], [150, 58], [158, 58]]}
  pine2: {kind: points, points: [[183, 36], [195, 36], [191, 62], [200, 62], [189, 98], [178, 62], [187, 62]]}
  pine3: {kind: points, points: [[207, 30], [214, 30], [212, 54], [217, 54], [210, 76], [203, 54], [208, 54]]}
  pines: {kind: union, a: {kind: union, a: {kind: union, a: slope, b: pine1}, b: pine2}, b: pine3}
  trees: {kind: union, a: frame, b: {kind: intersect, a: inside, b: pines}}
  # 3: birds, crescents in flight, each held by a bridge
  flock:
    kind: motifs
    motif: crescent
    as: paper
    size: 12mm
    spacing: 19mm
    angle: 90
    angle_jitter: 15
    size_jitter: 0.25
    seed: 4
    min_width: 0.8mm
    stroke: "M 36 146 C 60 150 90 143 130 149"
  birds: {kind: bridge, of: {kind: group, of: [frame, flock]}, width: 1.2mm}
  # 4: rolling hills with ice-ray fields
  hill_a: {kind: ellipse, center: [70, 30], radii: [95, 45]}
  hill_b: {kind: ellipse, center: [170, 24], radii: [90, 36]}
  hills_paper: {kind: intersect, a: inside, b: {kind: union, a: hill_a, b: hill_b}}
  fields_clip: {kind: ellipse, center: [70, 34], radii: [60, 22]}
  fields: {kind: tiling, preset: ice-ray, cell: 9mm, line: 1.4mm, border: 2mm, clip: fields_clip, as: holes}
  hills: {kind: union, a: frame, b: {kind: intersect, a: hills_paper, b: fields}}
  # 5: far hills
  far_a: {kind: ellipse, center: [40, 50], radii: [80, 40]}
  far_b: {kind: ellipse, center: [150, 46], radii: [110, 34]}
  far: {kind: union, a: frame, b: {kind: intersect, a: inside, b: {kind: union, a: far_a, b: far_b}}}
  # 6: the sky: the moon and the stars cut out
  moon: {kind: circle, center: [168, 128], radius: 17, as: holes}
  stars:
    kind: group
    of:
      - {kind: star, center: [40, 150], radius: 3, points: 5, as: holes}
      - {kind: star, center: [70, 140], radius: 2.2, points: 5, as: holes}
      - {kind: star, center: [100, 156], radius: 2.6, points: 5, as: holes}
      - {kind: star, center: [128, 124], radius: 2, points: 5, as: holes}
      - {kind: star, center: [206, 150], radius: 2.8, points: 5, as: holes}
      - {kind: star, center: [140, 152], radius: 1.8, points: 5, as: holes}
      - {kind: star, center: [212, 112], radius: 2, points: 5, as: holes}
  sky: {kind: intersect, a: inside, b: {kind: group, of: [moon, stars]}}
layers:
  - {design: front, material: {color: "#1c2430", repair: true}}
  - {design: trees, material: {color: "#2f4538"}}
  - {design: birds, material: {color: "#3b4a5c"}}
  - {design: hills, material: {color: "#5e7a5a"}}
  - {design: far, material: {color: "#8aa08a"}, spacer: 6mm}
  - {design: sky, material: {color: "#2c3e66"}}
stack: {spacing: 4mm, paper_thickness: 0.4mm, light: back, registration: holes, spacers: true}
