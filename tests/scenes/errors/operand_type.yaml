version: 1
name: operands
sheet: {width: 100mm, height: 100mm}
nodes:
  disc: {kind: circle, radius: 30}
  both: {kind: over, a: 3, b: disc}
design: [disc]
