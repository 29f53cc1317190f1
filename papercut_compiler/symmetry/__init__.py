"""Round paper-cuts: the `rosette` and `annuli` nodes and their geometry."""
