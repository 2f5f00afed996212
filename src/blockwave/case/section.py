"""What every section of a case file shares: strict validation, and the value types of
more than one section.

A section is a pydantic model (https://docs.pydantic.dev/latest/concepts/models/) that
refuses unknown keys (a misspelt key is an error, not a silent default), converts nothing
(``"0.1"`` is not a number, ``1`` is not ``true``), refuses infinite and NaN numbers, and
validates its defaults like given values.
"""

from __future__ import annotations

from typing import Annotated

from pydantic import BaseModel, ConfigDict, Field

Pair = Annotated[list[float], Field(min_length=2, max_length=2)]
Restitution = Annotated[float, Field(ge=0, le=1)]


class Section(BaseModel):
    """Common settings: strict types, no unknown keys, finite numbers."""

    model_config = ConfigDict(extra="forbid", strict=True, allow_inf_nan=False, validate_default=True)
