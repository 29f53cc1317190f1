"""Manufacturability: can the design really be cut (bridges, holes, strips)? Where not, and a repair.

Entry points (each module imports shapely; this package itself stays light for `papercut check`):

- `rules.check_manufacturable(region, material, sheet) -> list[Violation]`
- `repair.repair(region, material, sheet) -> (Region, list[str])`
- `provenance.attribute(violations, node_values, node_positions) -> list[Violation]`
- `markup.markup_pdf(region, violations, sheet) -> bytes`, `markup.markup_png(...) -> bytes`
"""
