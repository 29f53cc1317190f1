"""Plain leaf node kinds: shapes and SVG paths. Leaves with algorithms of their own (image,
tiling, voronoi, motifs, text) live in their own packages, node beside geometry."""
