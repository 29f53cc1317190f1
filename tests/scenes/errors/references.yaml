version: 1
name: references
sheet: {width: 100mm, height: 100mm}
nodes:
  disc: {kind: circle, radius: 30}
  left: {kind: union, a: right, b: disc}
  right: {kind: over, a: left, b: disc}
design: {kind: within, a: dsic, b: left}
