# A layered scene's depth helpers, all at once: one over a node that is no image, one naming no
# node (did-you-mean), and one used as an operand instead of as a layer's design.
version: 1
name: layer references
sheet: {width: 100mm, height: 100mm, margin: 5mm}
nodes:
  frame: {kind: frame, border: 8}
  d: {kind: depth, of: frame, layers: 3}
  photo: {kind: image, src: images/blank.png, at: [10, 10], width: 50mm}
  e: {kind: depth, of: phot, layers: 2}
  u: {kind: union, a: frame, b: e}
layers:
  - {design: d}
  - {design: u}
