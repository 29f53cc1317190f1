# yaml-language-server: $schema=../schemas/scene.schema.json
# A traditional round paper-cut (团花): a flower at the centre and concentric bands, each with
# its own symmetry, as folded paper gives it (after Liu et al.'s study of annuli):
#   centre  8 petals round an eye            dihedral 8
#   band 1  16 leaning teeth (a pinwheel)    cyclic 16
#   band 2  12 stars with pairs of dots      dihedral 12
#   band 3  cracked-ice lattice, folded      dihedral 12 (a kaleidoscope of one wedge)
# and a scalloped edge of 40 lobes. Each fill is drawn once, where its first copy goes.
version: 1
name: rosette
sheet: {width: 200mm, height: 200mm, margin: 5mm}
# Folding leaves slivers where a band's holes meet their mirror images at a fold line; the
# repair fills slits narrower than the blade and pushes holes apart, and says what it changed.
material: {min_bridge: 0.8mm, min_hole: 0.8mm, repair: true}
outputs: [pdf, hpgl, svg]
nodes:
  petal: {kind: ellipse, center: [100, 113.5], radii: [3.2, 7.5], as: holes}
  eye: {kind: circle, center: [100, 100], radius: 3, as: holes}
  flower: {kind: group, of: [petal, eye]}

  tooth: {kind: points, points: [[97.4, 126], [102.6, 126], [95.5, 140.5]], as: holes}

  star: {kind: star, center: [100, 153], radius: 7.5, ratio: 0.45, points: 5, as: holes}
  dot: {kind: circle, center: [86.3, 151.2], radius: 2.6, as: holes}
  stars: {kind: group, of: [star, dot]}

  ice: {kind: tiling, preset: ice-ray, cell: 7mm, line: 1.1mm, border: 0, as: holes}

  bands:
    kind: annuli
    center: [100, 100]
    radii: [0, 24, 42, 64, 84]
    fills: [flower, tooth, stars, ice]
    orders: [8, 16, 12, 12]
    symmetry: [dihedral, cyclic, dihedral, dihedral]
    fold: true
    rim: 1.6mm

  lobe: {kind: circle, center: [100, 187.5], radius: 4.5}
  scallops: {kind: rosette, of: lobe, order: 40, symmetry: cyclic, center: [100, 100]}
design: {kind: union, a: bands, b: scallops}
