"""The scene's `machine:` section: which device profile, and overrides of its settings."""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict, Field


class Machine(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)

    profile: str = Field("generic-hpgl", description="Device profile name; `papercut devices` lists them.")
