# yaml-language-server: $schema=../schemas/scene.schema.json
# A portrait in depth: one photograph split by the `depth` helper into four layers by
# intensity, behind a dark mat. Layer j keeps the pixels darker than its level, so a pixel is
# covered by as many sheets as it is dark and the stack, lit from behind, gives back the
# photograph's tones; with `dark_front` the layer of the darkest pixels is the front one and
# each layer behind grows round it. Every band is connected on its own (the paper's Section
# 3.2) to a ring of paper round the picture, which holds it in the box.
# Photograph: scikit-image's "astronaut" (Eileen Collins, NASA; public domain).
version: 1
name: depth portrait
sheet: {width: 200mm, height: 200mm, margin: 10mm}
material: {min_bridge: 0.5mm, min_hole: 0.6mm, repair: true}
outputs: [pdf, svg, lightbox]
nodes:
  photo:
    kind: image
    src: images/astronaut.png
    at: [10.5, 10.5]
    width: 179mm
    blur: 2px
    value: luminance
    connect: {strategy: fast, drop_specks_below: 0.4mm2}
    close: 3px
  portrait: {kind: depth, of: photo, layers: 4, order: dark_front, thresholds: [45, 85, 125, 170], border: 8mm}
  mat: {kind: frame, border: 14, corner_radius: 3}
layers:
  - {design: mat, material: {color: "#23262b"}}
  - {design: portrait, material: {color: "#f4efe6"}}
stack: {spacing: 4mm, paper_thickness: 0.3mm, light: back, registration: holes}
