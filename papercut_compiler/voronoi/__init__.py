"""Voronoi lattices (Figure 7 d): the `voronoi` node and its sites."""
