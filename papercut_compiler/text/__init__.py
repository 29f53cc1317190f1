"""Text (Figure 9): the `text` node and glyph outlines read with fontTools."""
