"""Image-based paper-cut designs (the paper's Section 3), one module per step.

    source      read a PNG/JPEG, refusing images over the pixel limit
    foreground  mask image, GrabCut (rectangle or scribbles), intelligent scissors
    threshold   value (max or min of RGB, or luminance), blur, multilayer_threshold (Section 3.1)
    edges       edge layers: Canny, difference of Gaussians (Figure 4)
    connect     connect_components until one 4-connected piece (Section 3.2)
    thicken     the path's oriented box, thresholded at its lightest pixel (Figure 5)
    cleanup     two rounds of morphological close
    vectorize   mask -> one smooth sub-pixel polygon in mm

Every array is indexed [row, col] with row 0 at the top of the image, as the file stores it.
"""

from __future__ import annotations


class StepError(ValueError):
    """A user-facing failure of one step; `loc` is the field path inside the image node."""

    def __init__(self, message: str, *loc: object):
        super().__init__(message)
        self.loc = loc
