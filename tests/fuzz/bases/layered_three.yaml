version: 1
name: three layers
sheet: {width: 120mm, height: 100mm, margin: 6mm}
material: {min_bridge: 0.8mm, min_hole: 0.8mm}
outputs: [pdf, svg, lightbox]
nodes:
  frame: {kind: frame, border: 8, corner_radius: 2}
  disc: {kind: circle, center: [60, 50], radius: 30}
  window: {kind: circle, center: [60, 50], radius: 20, as: holes}
  ring: {kind: circle, center: [60, 50], radius: 40}
  front: {kind: union, a: frame, b: {kind: intersect, a: ring, b: window}}
  hill: {kind: ellipse, center: [60, 24], radii: [50, 18]}
  middle: {kind: union, a: frame, b: hill}
  back: {kind: rectangle, center: [60, 50], size: [108, 88]}
layers:
  - {design: front, material: {color: "#202830"}}
  - {design: middle, material: {color: "#406050"}, spacer: 5mm}
  - {design: back, material: {color: "#a0b0c0"}, name: sky}
stack: {spacing: 3mm, paper_thickness: 0.3mm, light: back, registration: holes, spacers: true}
