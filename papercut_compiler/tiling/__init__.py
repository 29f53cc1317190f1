"""Isohedral tilings (Section 4): the `tiling` node, Tactile's 81 types, edge shapes, presets."""
