# yaml-language-server: $schema=../schemas/scene.schema.json
# Figure 6 of the paper, positive: a dahlia (the paper used a chrysanthemum), its foreground
# extracted by GrabCut from a rectangle, thresholded on the maximum of R, G and B.
# Positive: paper is the dark image, the shadows between the petals; the lit petals are cut away.
# In both designs the red paper is one connected piece.
# Photograph: "flower.jpg" shipped with scikit-learn, by vultilion on Flickr, CC BY 2.0.
version: 1
name: flower_positive
sheet: {width: 150mm, height: 150mm, margin: 8mm}
material: {min_bridge: 0.5mm, min_hole: 0.6mm, repair: true}
outputs: [pdf, svg]
nodes:
  dahlia:
    kind: image
    src: images/dahlia.jpg
    at: [-40.2, -5]
    width: 240mm
    foreground: {kind: grabcut, rect: [24%, 14%, 72%, 86%], iterations: 4}
    blur: 1.5px
    value: max
    layers:
      - {kind: threshold, interval: [0, 200]}
      - {kind: threshold, rect: [0%, 0%, 100%, 45%], interval: [0, 225]}   # the lit top of the flower
      - {kind: dog, sigma: 2px, threshold: 2.0, width: 1px}                # petal edges (Gooch et al.)
    polarity: positive
    connect: {strategy: fast, drop_specks_below: 0.3mm2}
design: dahlia
