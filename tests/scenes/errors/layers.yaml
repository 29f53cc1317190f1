# A layered scene's schema errors, all at once: a misspelt key in a layer, a colour that is not
# #rrggbb, a negative gap, a light that is neither back nor front.
version: 1
name: layer errors
sheet: {width: 100mm, height: 100mm, margin: 5mm}
nodes:
  frame: {kind: frame, border: 8}
layers:
  - {design: frame, materal: {color: "#222222"}}
  - {design: frame, material: {color: red}}
  - {design: frame, spacer: -2mm}
stack: {spacing: 3mm, light: side}
