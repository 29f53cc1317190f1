version: 1
name: two inline layers
sheet: {width: 80mm, height: 80mm, margin: 5mm}
outputs: [pdf, glb, 3mf]
layers:
  - design: {kind: union, a: {kind: frame, border: 6}, b: {kind: rectangle, center: [40, 40], size: [64, 12], corner_radius: 2}}
  - design: {kind: rectangle, center: [40, 40], size: [70, 70]}
    material: {color: "#ffcc00", opacity: 0.8}
stack: {spacing: 2mm, registration: marks, registration_size: 4mm}
