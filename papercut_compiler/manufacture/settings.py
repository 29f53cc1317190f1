"""The scene's `material:` section: the limits of paper and blade that checks use."""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict, Field

from ..schema.base import NonNegativeLength


class Material(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)

    min_bridge: NonNegativeLength = Field(0.5, description="Narrowest neck of paper that holds two parts together (mm).")
    min_hole: NonNegativeLength = Field(0.6, description="Smallest hole the blade can cut: its width (mm).")
