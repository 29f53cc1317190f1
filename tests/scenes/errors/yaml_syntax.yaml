version: 1
name: broken yaml
sheet: {width: 100mm, height: 100mm
nodes:
  disc: {kind: circle, radius: 30}
design: disc
