"""Motifs along strokes (Section 4, Figures 8 and 9): the `motifs` node, strokes, placement, the library."""
