"""Layered paper-cuts (shadow boxes): several one-piece designs stacked front to back.

- model.py: the scene's `layers:` and `stack:` sections.
- views.py: each layer seen as a scene of its own, so it is checked exactly as a design is.
- build.py: the layers checked, registered and written (cut files, the combined PDF, report).
- registration.py, spacers.py, checks.py: the pin holes, the spacer frames, the stack's warnings.
- depth.py: the `depth` helper, one photograph split into layers by intensity.
- pdf.py, markup.py: the combined PDF and the `check --markup` pages of every layer.
- stack.py: the values the previews read; lightbox.py and model3d.py draw them.

Nothing heavy is imported at package import: `papercut check` stays fast.
"""
