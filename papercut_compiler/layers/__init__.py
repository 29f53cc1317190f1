"""Layered paper-cuts (shadow boxes): several one-piece designs stacked front to back.

`stack` holds the values the previews read (`Stack`, `StackLayer`); the scene side (checking
each layer, registration, spacers, the depth helper) lives in the other modules here. Nothing
heavy is imported at package import: `papercut check` stays fast.
"""
