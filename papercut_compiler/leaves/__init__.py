"""Leaf node kinds: one module per kind of source (shapes, SVG paths, images, patterns, text)."""
