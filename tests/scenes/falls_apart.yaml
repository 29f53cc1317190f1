# yaml-language-server: $schema=../../schemas/scene.schema.json
# Deliberately invalid: a ring cut by a bar with the unsafe difference falls apart in two.
version: 1
name: falls apart
sheet: {width: 100mm, height: 100mm, margin: 5mm}
nodes:
  disc: {kind: circle, radius: 40}
  bar: {kind: rectangle, size: [90, 6]}
design: {kind: difference, a: disc, b: bar}
