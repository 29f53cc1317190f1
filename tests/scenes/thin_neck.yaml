# yaml-language-server: $schema=../../schemas/scene.schema.json
# Deliberately not manufacturable: a neck 0.3 mm wide and a hole 0.4 mm wide.
version: 1
name: thin neck
sheet: {width: 100mm, height: 60mm, margin: 5mm}
nodes:
  left: {kind: circle, center: [30, 30], radius: 15}
  right: {kind: circle, center: [70, 30], radius: 15}
  neck: {kind: rectangle, center: [50, 30], size: [30, 0.3]}
  tiny: {kind: circle, center: [30, 30], radius: 0.2, as: holes}
  both: {kind: group, of: [left, right]}
  joined: {kind: union, a: both, b: neck}
design: {kind: intersect, a: joined, b: tiny}
