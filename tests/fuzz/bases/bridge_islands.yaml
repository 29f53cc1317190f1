version: 1
name: bridged islands
sheet: {width: 100mm, height: 80mm, margin: 5mm}
material: {min_bridge: 0.8mm, min_hole: 0.8mm}
nodes:
  panel: {kind: rectangle, center: [50, 40], size: [90, 70], corner_radius: 3}
  holes:
    kind: group
    of:
      - {kind: circle, center: [30, 40], radius: 12, as: holes}
      - {kind: rectangle, center: [70, 40], size: [22, 30], as: holes}
  islands:
    kind: group
    of:
      - {kind: circle, center: [30, 40], radius: 6}
      - {kind: star, center: [70, 40], radius: 8, points: 6}
  cut: {kind: union, a: {kind: intersect, a: panel, b: holes}, b: islands}
  face: {kind: circle, center: [30, 52], radius: 2}
design: {kind: bridge, of: cut, width: 1.2mm, count: 1, style: shortest, avoid: face}
