"""What a reporter is: the base class, and the records the engine hands to it.

A reporter says what it needs and when (like OpenMM's reporters): its
``every`` (steps between calls; None: only when breaks are read) and the hooks
it overrides. The engine looks at which hooks a reporter overrides once, when
the run starts, and calls only those; a hook left as the base class's costs
nothing. Reporters own their results; the runner reads them after the run.

Hooks, in the order the engine calls them at a step:

``on_breaks(engine, step, breaks)``
    The bonds that broke (the same :class:`Breaks` on every rank).
``watch(engine, step)``
    Sorted bond ids whose force state this reporter needs at this step.
``on_states(engine, step, states)``
    The force states of the watched bonds counted on this rank (a
    :class:`~eild_lmp.laws.BondStates`; called when any reporter watches).
``on_step(engine, step)``
    Everything else, every ``every`` steps.

and ``start(engine)`` before the loading, ``finish(engine)`` after the post
steps. ``checkpoint(engine)`` returns the state that must survive a restart
(None: nothing) and ``restore(engine, state)`` takes it back; checkpoints are
keyed by :attr:`Reporter.name`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

#: the hooks the engine dispatches to
HOOKS = ("start", "on_breaks", "watch", "on_states", "on_step", "finish", "checkpoint", "restore")


@dataclass
class Breaks:
    """Bonds that broke, as the engine read them at one step (the same on every rank).

    Attributes
    ----------
    step : int
        The step the break buffer was read at.
    bond_id : ndarray of int64
        Sorted bond ids.
    contact_point : ndarray (n, 3)
        Contact point of each bond at the break [m].
    mode : ndarray of int or None
        1 tensile, 2 shear, when the bond law reports it.
    fn, fs : ndarray or None
        The force state that broke the bond [N] (tension +), when the law reports it.
    steps : ndarray of int64
        Step of each break (earlier than ``step`` when the buffer is read every N steps).
    """

    step: int
    bond_id: np.ndarray
    contact_point: np.ndarray
    mode: np.ndarray | None = None
    fn: np.ndarray | None = None
    fs: np.ndarray | None = None
    steps: np.ndarray | None = None

    def __post_init__(self):
        if self.steps is None:
            self.steps = np.full(len(self.bond_id), self.step, np.int64)

    def __len__(self) -> int:
        return len(self.bond_id)


class BreakState(NamedTuple):
    """The force state that broke one bond.

    Attributes
    ----------
    fn, fs : float
        Normal (tension +) and shear force [N].
    state_step : int
        Step the state was taken at.
    mode : int or None
        1 tensile, 2 shear when the bond law said; None: decided from the force state
        (:func:`eild_lmp.run.summary.break_modes`).
    """

    fn: float
    fs: float
    state_step: int
    mode: int | None = None


class Reporter:
    """Base class of the engine's reporters: every hook a no-op, nothing checkpointed.

    Attributes
    ----------
    every : int or None
        Steps between calls of the per-step hooks; None: called only at the
        steps the engine reads breaks (``on_breaks``).
    name : str
        Key of the reporter's state in a checkpoint (default: the class name).
    break_trigger : bool
        The reporter can have the engine's hook called from C++ at the steps
        with breaks (:meth:`install_break_trigger`), so no per-step Python call
        is needed for it.
    """

    every: int | None = None
    break_trigger = False

    @property
    def name(self) -> str:
        return type(self).__name__

    def start(self, eng) -> None:
        """Before the first loading step."""

    def on_breaks(self, eng, step: int, breaks: Breaks) -> None:
        """Bonds broke (called on every rank with the same breaks)."""

    def watch(self, eng, step: int) -> np.ndarray:
        """Sorted bond ids whose force state is needed at this step."""
        return _NO_BONDS

    def on_states(self, eng, step: int, states) -> None:
        """Force states of the watched bonds counted on this rank."""

    def on_step(self, eng, step: int) -> None:
        """Every ``every`` steps, after breaks and states."""

    def finish(self, eng) -> None:
        """After the post-peak steps."""

    def checkpoint(self, eng):
        """The state to keep in a checkpoint (collective), or None."""
        return None

    def restore(self, eng, state) -> None:
        """Take back a checkpointed state (after the engine attached the reporter)."""

    def install_break_trigger(self, eng, cfunc) -> None:
        """Have ``cfunc(None, step)`` called at the steps with breaks (``break_trigger`` reporters)."""
        raise NotImplementedError


_NO_BONDS = np.empty(0, np.int64)


def overrides(reporter: Reporter, hook: str) -> bool:
    """Whether a reporter has its own ``hook`` (the engine calls only those)."""
    if hook not in HOOKS:
        raise ValueError(f"unknown hook {hook!r}")
    return getattr(type(reporter), hook) is not getattr(Reporter, hook)


__all__ = ["Breaks", "BreakState", "HOOKS", "Reporter", "overrides"]
