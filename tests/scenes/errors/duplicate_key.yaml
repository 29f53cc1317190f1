version: 1
name: duplicate
sheet: {width: 100mm, height: 100mm}
nodes:
  disc: {kind: circle, radius: 30}
  disc: {kind: circle, radius: 20}
design: disc
