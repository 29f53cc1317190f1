# yaml-language-server: $schema=../schemas/scene.schema.json
# Figure 4 of the paper: detected edges keep outlines that thresholding loses. The dark tones
# alone give the coffee and the shadows but no cup; a Canny edge layer, merged with OR inside
# a polygon around the cup and saucer (the wood grain stays out), draws the white china's rims.
# Photograph: scikit-image's "coffee" (Rachel Michetti, CC0).
version: 1
name: edges
sheet: {width: 200mm, height: 140mm, margin: 8mm}
material: {min_bridge: 0.5mm, min_hole: 0.6mm, repair: true}
outputs: [pdf, svg]
nodes:
  cup:
    kind: image
    src: images/coffee.png
    at: [10, 10]
    width: 180mm
    blur: 2px
    value: luminance   # the coffee is dark in luminance but bright in max(R, G, B)
    layers:
      - kind: threshold
        interval: [0, 60]
        polygon: &cup [[30%, 0%], [76%, 0%], [92%, 30%], [95%, 62%], [85%, 92%], [60%, 100%],
                       [30%, 100%], [14%, 85%], [11%, 60%], [18%, 35%]]
      - {kind: threshold, rect: [36%, 10%, 63%, 42%], interval: [0, 150]}   # the coffee
      - kind: canny
        low: 120
        high: 250
        width: 3px
        merge: or
        polygon: *cup
    connect: {drop_specks_below: 0.5mm2}
  border: {kind: frame, border: 5, corner_radius: 3}
design: {kind: within, a: cup, b: border}
