# yaml-language-server: $schema=../schemas/scene.schema.json
# Figure 15 (left): a couple dancing among procedurally generated trees. The trees are made by
# repetition rather than drawn: a round tree's crown is a disc with a rosette of 14 scallops, a
# rosette of 8 leaves round an eye, and 18 willow leaves on a ring whose sizes and turns are
# jittered from a seed; a pine is three tiers pierced by sawtooth needles. The left pair is
# mirrored to make the right pair. The couple are silhouettes: heads, torsos and a flaring skirt
# as path data, limbs as bands stretched along strokes (skeletal strokes), a tapered ribbon in
# her hand; crescents and petals are cut in their clothes. Everything stands on a hill with
# grass and flowers cut along it, under a sun and two clouds hanging from the frame.
version: 1
name: fig15_couple
sheet: {width: 280mm, height: 180mm, margin: 8mm}
material: {min_bridge: 0.8mm, min_hole: 0.8mm}
nodes:
  frame: {kind: frame, border: 6, corner_radius: 5}

  # --- the ground: a low hill, with flowers cut along it -------------------------------------
  hill:
    kind: path
    d: "M 14 14 L 266 14 L 266 40 C 230 46 190 36 140 40 C 90 44 50 35 14 41 Z"
  ground_flowers:
    kind: motifs
    motif: petal
    min_width: 0.8mm
    size: 7mm
    spacing: 12mm
    stroke: "M 24 20.5 C 90 24.5 190 16.5 256 20.5"
  grass:
    kind: motifs
    motif: sawtooth
    min_width: 0.8mm
    size: 7mm
    spacing: 4.2mm
    stroke: "M 20 31.5 C 90 34.5 190 28.5 260 31.5"
  ground: {kind: intersect, a: hill, b: {kind: group, of: [ground_flowers, grass]}}

  # --- the sun hangs from the frame, its rays cut as petals ----------------------------------
  sun_disc: {kind: circle, center: [140, 157], radius: 15}
  ray: {kind: ellipse, center: [140, 147.5], radii: [1.5, 3.6], as: holes}
  rays: {kind: rosette, of: ray, order: 12, symmetry: cyclic, center: [140, 157]}
  sun: {kind: intersect, a: sun_disc, b: rays}

  # --- the man, dancing on his right foot, his left arm raised to her hand -------------------
  man_head: {kind: circle, center: [120, 113], radius: 6}
  man_cap: {kind: path, d: "M 113.5 114 C 114 122 126 122 126.5 114 L 128 113 L 113 113 Z"}
  man_torso: {kind: path, d: "M 112 104 C 115 107 125 107 128 104 L 125.5 79 L 114.5 79 Z"}
  man_limbs:
    kind: motifs
    as: paper
    motif: band
    fit: stretch
    size: 5mm
    stroke: >-
      M 117 81 L 111 63 L 103 46  M 123 81 L 126 61 L 129 41
      M 126 102 C 133 107 137 113 141 118  M 114 102 C 106 98 101 91 104 84
  man_feet:
    kind: group
    of:
      - {kind: ellipse, center: [101, 45], radii: [5, 2.2], angle: 25}
      - {kind: ellipse, center: [132, 40.5], radii: [5, 2.2]}
  man_neck: {kind: rectangle, center: [120, 106], size: [4.5, 6]}
  man_paper: {kind: group, of: [man_head, man_cap, man_neck, man_torso, man_limbs, man_feet]}
  man_buttons:
    kind: motifs
    motif: crescent
    min_width: 0.8mm
    size: 6mm
    count: 3
    stroke: "M 120 100 L 120 84"
  man: {kind: intersect, a: man_paper, b: man_buttons}

  # --- the woman, her skirt flaring as she turns --------------------------------------------
  woman_head: {kind: circle, center: [160, 111], radius: 5.5}
  woman_bun: {kind: circle, center: [165.5, 114], radius: 3.2}
  woman_torso: {kind: path, d: "M 154 102 C 157 104.5 163 104.5 166 102 L 163 84 L 157 84 Z"}
  woman_skirt:
    kind: path
    d: "M 156.5 87 L 163.5 87 C 170 77 177 66 181 57 C 172 54 150 55 138 59 C 145 68 151 78 156.5 87 Z"
  woman_limbs:
    kind: motifs
    as: paper
    motif: band
    fit: stretch
    size: 4mm
    stroke: >-
      M 155 100 C 150 106 145 112 141 118  M 165 100 C 170 101 174 102 178 105
      M 155 58 L 152 41  M 166 57 L 171 41
  woman_feet:
    kind: group
    of:
      - {kind: ellipse, center: [150.5, 40.5], radii: [4, 1.8]}
      - {kind: ellipse, center: [173, 40.5], radii: [4, 1.8]}
  hands: {kind: circle, center: [141, 118], radius: 2.6}
  her_hand: {kind: circle, center: [178, 105], radius: 2.4}
  scarf:
    kind: motifs
    as: paper
    motif: brush
    fit: stretch
    size: 5mm
    stroke: "M 178 105 C 190 108 182 122 192 128 C 198 132 198 140 190 144"
  woman_neck: {kind: rectangle, center: [160, 104.5], size: [3.6, 5]}
  woman_paper: {kind: group, of: [woman_head, woman_bun, woman_neck, woman_torso, woman_skirt, woman_limbs, woman_feet, hands, her_hand, scarf]}
  skirt_pattern:
    kind: motifs
    motif: petal
    min_width: 0.8mm
    size: 5mm
    count: 6
    stroke: "M 146 64 C 155 62 168 61 176 62"
  skirt_waves:
    kind: motifs
    motif: crescent
    min_width: 0.8mm
    size: 6mm
    count: 4
    stroke: "M 153 74 C 159 72 165 72 171 73"
  woman_holes: {kind: group, of: [skirt_pattern, skirt_waves]}
  woman: {kind: intersect, a: woman_paper, b: woman_holes}

  couple: {kind: union, a: man, b: woman}

  # --- a round tree: a scalloped crown pierced by leaves on winding branches ----------------
  crown_disc: {kind: circle, center: [50, 112], radius: 27}
  scallop: {kind: circle, center: [50, 139], radius: 6.5}
  scallops: {kind: rosette, of: scallop, order: 14, symmetry: cyclic, center: [50, 112]}
  crown: {kind: union, a: crown_disc, b: scallops}
  trunk:
    kind: path
    d: "M 44 36 C 47 50 47 70 46 100 L 54 100 C 53 70 53 50 56 36 Z"
  inner_leaf: {kind: ellipse, center: [50, 123], radii: [2.4, 7], as: holes}
  inner_leaves: {kind: rosette, of: inner_leaf, order: 8, symmetry: cyclic, center: [50, 112]}
  eye: {kind: circle, center: [50, 112], radius: 2.2, as: holes}
  outer_leaves:
    kind: motifs
    motif: willow_leaf
    min_width: 0.8mm
    size: 9mm
    count: 18
    angle: 55
    size_jitter: 0.12
    angle_jitter: 10
    seed: 3
    stroke: "M 72 112 A 22 22 0 1 1 28 112 A 22 22 0 1 1 72 112 Z"
  leaves: {kind: group, of: [inner_leaves, eye, outer_leaves]}
  round_tree_paper: {kind: union, a: crown, b: trunk}
  round_tree: {kind: intersect, a: round_tree_paper, b: leaves}

  # --- a pine: three tiers with sawtooth edges, pierced along their middles -----------------
  pine_tiers:
    kind: group
    of:
      - {kind: points, points: [[71, 56], [97, 56], [84, 76]]}
      - {kind: points, points: [[73.5, 69], [94.5, 69], [84, 87]]}
      - {kind: points, points: [[76, 81], [92, 81], [84, 98]]}
  pine_trunk: {kind: rectangle, center: [84, 47], size: [5, 20]}
  pine_paper: {kind: group, of: [pine_tiers, pine_trunk]}
  pine_needles:
    kind: motifs
    motif: sawtooth
    min_width: 0.8mm
    size: 5mm
    spacing: 3.5mm
    stroke: "M 75 60 L 93 60  M 77 73 L 91 73  M 79.5 85 L 88.5 85"
  pine: {kind: intersect, a: pine_paper, b: pine_needles}

  trees_left: {kind: group, of: [round_tree, pine]}
  trees_right: {kind: mirror, axis: x, about: [140, 0], of: trees_left}
  trees: {kind: group, of: [trees_left, trees_right]}

  sky_clouds:
    kind: motifs
    as: paper
    motif: cloud
    size: 12mm
    count: 1
    stroke: "M 58 160.5 L 88 160.5  M 192 160.5 L 222 160.5"
  scene_paper: {kind: group, of: [frame, ground, sun, sky_clouds]}
  with_trees: {kind: union, a: scene_paper, b: trees}
design: {kind: union, a: with_trees, b: couple}
