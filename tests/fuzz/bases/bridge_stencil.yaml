version: 1
name: stencil word
sheet: {width: 140mm, height: 60mm, margin: 5mm}
material: {min_bridge: 0.8mm, min_hole: 0.8mm}
nodes:
  panel: {kind: rectangle, center: [70, 30], size: [130, 50], corner_radius: 3}
  word: {kind: text, text: BOARD, as: holes, stencil: true, size: 14mm}
design: {kind: intersect, a: panel, b: word}
