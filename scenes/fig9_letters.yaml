# yaml-language-server: $schema=../schemas/scene.schema.json
# Figure 9: the WATER and FIRE patterns synthesised along two letterforms. Each letter is a
# broad band of paper drawn along its strokes (a `band` motif stretched along each stroke, the
# skeletal stroke itself), and its pattern is cut as holes along the same strokes: water curls
# along a script "W" (a smooth stroke through points), flames along an "F" (three straight
# strokes; on the stem they are turned to rise). An even count leaves the W's middle peak free
# of a crumpled motif. The letters hang from a frame, and each name,
# set in Vera Bold, stands on the frame's lower border.
version: 1
name: fig9_letters
sheet: {width: 270mm, height: 180mm, margin: 8mm}
material: {min_bridge: 0.8mm, min_hole: 0.8mm}
nodes:
  frame: {kind: frame, border: 7, corner_radius: 6}
  w_band: {kind: motifs, as: paper, motif: band, fit: stretch, size: 20mm, points: &w [[27, 170], [30, 120], [42, 58], [56, 44], [70, 74], [80, 118], [90, 74], [104, 44], [118, 58], [130, 120], [133, 170]]}
  w_water: {kind: motifs, motif: water, min_width: 0.8mm, size: 11mm, count: 24, points: *w}
  w_letter: {kind: intersect, a: w_band, b: w_water}
  f_band:
    kind: motifs
    as: paper
    motif: band
    fit: stretch
    size: 20mm
    stroke: "M 180 22 L 180 170 M 171 140 L 252 140 M 171 94 L 236 94"
  f_stem: {kind: motifs, motif: fire, min_width: 0.8mm, size: 14mm, spacing: 15mm, angle: -90, stroke: "M 180 46 L 180 168"}
  f_bars: {kind: motifs, motif: fire, min_width: 0.8mm, size: 13.5mm, spacing: 11mm, stroke: "M 194 140 L 250 140 M 194 94 L 234 94"}
  f_fire: {kind: group, of: [f_stem, f_bars]}
  f_joined: {kind: union, a: f_band, b: frame}
  f_letter: {kind: intersect, a: f_joined, b: f_fire}
  word_w: {kind: text, text: WATER, font: Vera-Bold, size: 11mm, at: [80, 14.6], valign: baseline, letter_spacing: 1.2mm}
  word_f: {kind: text, text: FIRE, font: Vera-Bold, size: 11mm, at: [222, 14.6], valign: baseline, letter_spacing: 1.2mm}
  with_w: {kind: union, a: f_letter, b: w_letter}
  with_words: {kind: union, a: with_w, b: word_w}
design: {kind: union, a: with_words, b: word_f}
