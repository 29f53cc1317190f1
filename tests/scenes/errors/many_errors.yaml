version: 1
name: many errors
sheet: {width: 100mm, hieght: 100mm}
nodes:
  disc: {kind: circle, radus: 30}
  star: {kind: cirle, radius: 10}
  box: {kind: rectangle, size: [20, 12mn]}
  poly: {kind: polygon, radius: 10, sides: 2}
design: {kind: ovr, a: disc, b: box}
