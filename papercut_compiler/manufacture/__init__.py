"""Manufacturability: can the design really be cut (bridges, holes, strips)? Where not, and a repair.

Entry points (each module imports shapely; this package itself stays light for `papercut check`):

- `stage.manufacturability(region, material, sheet, values, positions)`: the pipeline's stage
  in one call (repair when the scene asks, check, name each violation's node)
- `rules.check_manufacturable(region, material, sheet) -> list[Violation]`
- `repair.repair(region, material, sheet) -> (Region, list[str])`
- `provenance.attribute(violations, node_values, node_positions) -> list[Violation]`
- `local.thin_cuts(...)`: the hole rule's measurement, tile by tile, remembered by content
  (`local.clear()` forgets it)
- `markup.markup_pdf(region, violations, sheet) -> bytes`, `markup.markup_png(...) -> bytes`
"""
