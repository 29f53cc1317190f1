# yaml-language-server: $schema=../schemas/scene.schema.json
# Figure 8: the motif sheet. Each built-in motif of Chinese paper-cutting is placed along a
# gently waving stroke and cut as holes from one panel; a border of sawtooth teeth runs round
# a closed stroke inside the panel's edge. Motifs bend with the stroke (skeletal strokes), and
# `min_width` rounds their sharp tips to the material's min_hole, so the blade can cut them.
version: 1
name: fig8_motifs
sheet: {width: 180mm, height: 270mm, margin: 8mm}
material: {min_bridge: 0.8mm, min_hole: 0.8mm}
nodes:
  panel: {kind: rectangle, size: [164, 254], corner_radius: 6}
  border:
    kind: motifs
    stroke: >-
      M 27 17 L 153 17 A 10 10 0 0 1 163 27 L 163 243 A 10 10 0 0 1 153 253
      L 27 253 A 10 10 0 0 1 17 243 L 17 27 A 10 10 0 0 1 27 17 Z
    motif: sawtooth
    size: 6mm
    spacing: 4mm
    min_width: 0.8mm
  crescent: {kind: motifs, motif: crescent, min_width: 0.8mm, size: 15mm, spacing: 5.5mm, stroke: "M 30 228 C 70 242 110 214 150 228"}
  sawtooth: {kind: motifs, motif: sawtooth, min_width: 0.8mm, size: 13mm, spacing: 6.5mm, stroke: "M 30 198 C 70 212 110 184 150 198"}
  water: {kind: motifs, motif: water, min_width: 0.8mm, size: 15mm, spacing: 26mm, stroke: "M 25 166 C 70 180 110 152 155 166"}
  fire: {kind: motifs, motif: fire, min_width: 0.8mm, size: 17mm, spacing: 12mm, stroke: "M 28 134 C 70 146 110 122 152 134"}
  cloud: {kind: motifs, motif: cloud, min_width: 0.8mm, size: 12mm, spacing: 36mm, stroke: "M 22 104 C 70 116 110 92 158 104"}
  petal: {kind: motifs, motif: petal, min_width: 0.8mm, size: 15mm, spacing: 10mm, alternate: true, stroke: "M 30 72 C 70 84 110 60 150 72"}
  willow: {kind: motifs, motif: willow_leaf, min_width: 0.8mm, size: 16mm, spacing: 6mm, angle: 30, stroke: "M 30 40 C 70 52 110 28 150 40"}
  holes: {kind: group, of: [border, crescent, sawtooth, water, fire, cloud, petal, willow]}
design: {kind: intersect, a: panel, b: holes}
