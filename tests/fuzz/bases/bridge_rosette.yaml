version: 1
name: symmetric bridges
sheet: {width: 100mm, height: 100mm, margin: 5mm}
nodes:
  disc: {kind: polygon, center: [50, 50], radius: 40, sides: 6}
  ring: {kind: polygon, center: [50, 50], radius: 30, sides: 6, as: holes}
  heart: {kind: polygon, center: [50, 50], radius: 20, sides: 6}
  cut: {kind: union, a: {kind: intersect, a: disc, b: ring}, b: heart}
design: {kind: bridge, of: cut, symmetric: true}
