"""The base of every configuration section: strict, frozen, finite, no booleans for numbers.

The scene's sections (:mod:`eild_lmp.scene`) and each loading test's ``[loading]`` model
(:mod:`eild_lmp.loadings`) derive from :class:`Section`, so that a key is validated the same
way wherever it is declared.
"""

from __future__ import annotations

import typing
from typing import Literal

from pydantic import BaseModel, ConfigDict, model_validator

#: a key's word for "derive it from the specimen" (its description says how)
Auto = Literal["auto"]


class Section(BaseModel):
    """A TOML table: unknown keys refused, values frozen, numbers finite."""

    # finite numbers only (dt_s = inf passed as a positive float); booleans are no numbers (pydantic's lax
    # mode reads young_GPa = true as 1.0)
    model_config = ConfigDict(extra="forbid", frozen=True, validate_default=True, allow_inf_nan=False)

    @model_validator(mode="before")
    @classmethod
    def _no_booleans_as_numbers(cls, data):
        if isinstance(data, dict):
            for key, value in data.items():
                field = cls.model_fields.get(key)
                if isinstance(value, bool) and field is not None and not _takes_bool(field.annotation):
                    raise ValueError(f"{key} = {str(value).lower()}: a boolean where a number or a word is expected")
        return data


def _takes_bool(annotation) -> bool:
    """Whether a field's type admits a boolean (bool itself, or a union or annotation holding it)."""
    if annotation is bool:
        return True
    return any(_takes_bool(a) for a in typing.get_args(annotation))


__all__ = ["Auto", "Section"]
