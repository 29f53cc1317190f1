# yaml-language-server: $schema=../schemas/scene.schema.json
# Figure 6 of the paper, positive: a dahlia (the paper used a chrysanthemum), its foreground
# extracted by GrabCut from a rectangle. Each petal is a cup whose lit rim stands against the
# shaded inside of the next: a difference of Gaussians, darker than the petal-sized mean,
# finds the cups. The value is the minimum of R, G and B (for an orange flower its blue: the
# maximum, its red, is nearly flat over the petals), and the photograph is read at twice its
# resolution so that the rims, two to four of its pixels wide, survive the closes.
# Positive: paper is the dark image, the shaded cups; the lit rims are cut away.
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
    blur: 1px
    value: min
    upsample: 2
    close: 1px
    layers:
      - {kind: dog, sigma: 1.5px, k: 4, threshold: 3, width: 1px}   # the shaded cups
    polarity: positive
    connect: {strategy: fast, drop_specks_below: 0.3mm2}
design: dahlia
