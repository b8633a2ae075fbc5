"""Sentences of the notebooks whose claim depends on the numbers (issue 24, item 1): each
function says only what holds for the values it is given, and is tested where the claim
holds and where it does not.  Words only; the numbers come from the core."""

from __future__ import annotations

from typing import Sequence

__all__ = ["pointing_origin"]


def pointing_origin(inherited_deg: Sequence[float], from_separation_deg: Sequence[float]) -> str:
    """Where the upper stage's pointing error comes from, over the study's cases: the
    coning the vehicle inherits at staging, or the separation (deg, one value per case)."""
    pairs = list(zip(inherited_deg, from_separation_deg))
    if pairs and all(i >= s for i, s in pairs):
        return "Much of it is inherited"
    if pairs and all(i < s for i, s in pairs):
        return "Most of it comes from the separation, less is inherited"
    return "Part of it is inherited"
