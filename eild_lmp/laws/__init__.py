"""The bond laws: one class each, looked up by the scene's ``[solver] bond_law``.

>>> from eild_lmp.laws import bond_law
>>> bond_law("jcfpm").keeps_broken_bonds
True
"""

from eild_lmp.laws.base import HUGE, BondLaw, BondStates, BreakRows
from eild_lmp.laws.bpm_rotational import BpmRotational
from eild_lmp.laws.jcfpm import JCFpm

#: the registry: the only place that knows the laws' names
LAWS: dict[str, type[BondLaw]] = {law.name: law for law in (JCFpm, BpmRotational)}


def bond_law(name: str) -> BondLaw:
    """The bond law of a scene's ``[solver] bond_law``."""
    try:
        return LAWS[name]()
    except KeyError:
        raise ValueError(f"unknown bond law {name!r}; one of {sorted(LAWS)}") from None


__all__ = ["HUGE", "LAWS", "BondLaw", "BondStates", "BreakRows", "BpmRotational", "JCFpm", "bond_law"]
