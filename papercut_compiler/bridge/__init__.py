"""Bridges: straight strips of paper that join a design that falls apart into one piece.

- `paper.py`: the paper around a candidate bridge, indexed so that each test is local.
- `candidates.py`: where bridges may go (shortest lines between pieces, or rays in fixed
  directions for `angle` and the stencil style).
- `solve.py`: the greedy join (Kruskal over candidates, shortest first) and its result.
- `bulk.py`: many candidates built and tested at once (vectorised), in rounds of Kruskal's
  forest (solve.py), so a thousand islands take a fraction of a second; what its tests
  cannot decide goes to the exact one-by-one build.
- `node.py`: the `bridge` node kind; `text` with `stencil: true` uses `solve.bridge_holes`.

Heavy libraries are imported inside functions, so `papercut check` stays fast.
"""
