# yaml-language-server: $schema=../schemas/scene.schema.json
# Figure 9 cut as a stencil: the letters of fig9_letters, the same script "W" and "F" (broad
# bands along their strokes with water curls and flames cut out of them, seen inside the same
# frame), are cut out of a card as holes, so the curls and flames stay behind as islands of
# paper inside the letters. Every island hangs from the letter's edge by the stencil style's
# bridges: straight, vertical or horizontal, through the narrowest paper around it, one an
# island (two for one too large to hold still). The names are stencil text on the card's lower
# border, their counters bridged the same way.
version: 1
name: fig9_stencil
sheet: {width: 270mm, height: 180mm, margin: 8mm}
material: {min_bridge: 0.8mm, min_hole: 0.75mm}  # a 0.78 mm web of fig9_letters is a slit here
nodes:
  card: {kind: rectangle, size: [254, 164], corner_radius: 6}
  inside: {kind: rectangle, size: [240, 150]}  # the inside of fig9_letters' frame (border 7)
  w_band: {kind: motifs, as: paper, motif: band, fit: stretch, size: 20mm, points: &w [[27, 170], [30, 120], [42, 58], [56, 44], [70, 74], [80, 118], [90, 74], [104, 44], [118, 58], [130, 120], [133, 170]]}
  w_water: {kind: motifs, motif: water, min_width: 0.8mm, size: 11mm, count: 24, points: *w}
  w_letter: {kind: intersect, a: {kind: and, a: w_band, b: inside}, b: w_water}
  f_band:
    kind: motifs
    as: paper
    motif: band
    fit: stretch
    size: 20mm
    stroke: "M 180 22 L 180 170 M 171 140 L 252 140 M 171 94 L 236 94"
  f_stem: {kind: motifs, motif: fire, min_width: 0.8mm, size: 14mm, spacing: 15mm, angle: -90, stroke: "M 180 46 L 180 160"}
  f_bars: {kind: motifs, motif: fire, min_width: 0.8mm, size: 13.5mm, spacing: 11mm, stroke: "M 194 140 L 250 140 M 194 94 L 234 94"}
  f_fire: {kind: group, of: [f_stem, f_bars]}
  f_letter: {kind: intersect, a: {kind: and, a: f_band, b: inside}, b: f_fire}
  letters: {kind: group, of: [w_letter, f_letter]}
  word_w: {kind: text, text: WATER, font: Vera-Bold, size: 11mm, at: [80, 14.6], valign: baseline, letter_spacing: 1.2mm, as: holes, stencil: true}
  word_f: {kind: text, text: FIRE, font: Vera-Bold, size: 11mm, at: [222, 14.6], valign: baseline, letter_spacing: 1.2mm, as: holes, stencil: true}
  names: {kind: group, of: [word_w, word_f]}
  named: {kind: intersect, a: card, b: names}
design: {kind: bridge, of: {kind: difference, a: named, b: letters}, style: stencil, width: 1.2mm}
