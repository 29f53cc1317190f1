# Misspelt kinds inside a node, and values no branch of a union takes: one error each.
version: 1
name: sub-kinds
sheet: {width: 200mm, height: 200mm}
nodes:
  photo:
    kind: image
    src: photo.png
    at: [20, 20]
    width: 100mm
    foreground: {kind: grabcutt, rect: [10%, 0%, 90%, 100%]}
    layers: [{kind: threshold, interval: [0, 90]}, {kind: treshold, interval: [0, 140]}]
    connect: {stratgy: fast}
  flip: {kind: mirror, of: disc, axis: z}
  big: {kind: scale, of: disc, factor: twice}
  bands: {kind: annuli, radii: [0, 10], fills: [disc], orders: [2], symmetry: cyclc}
  disc: {kind: circle, radius: 30}
  pts: {kind: points, points: [[0, 0], [10, 0], [10]]}
design: {kind: cirlce, radius: 20}
