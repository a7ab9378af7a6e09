"""The one exception of the campaign package."""

from __future__ import annotations

__all__ = ["CampaignError"]


class CampaignError(ValueError):
    """A campaign cannot be set up, resumed or extended; ``str(exc)`` is one line."""
