"""What a bond law declares: its LAMMPS commands, its coefficient table, how to read what it writes.

A bond law is one class (like ASE's calculators: one class per engine that says
what it provides). Everything the deck writer, the engine, the runner, the
specimen and the two-particle tests need to know about a law is an attribute
or a method of it; nothing elsewhere branches on the law's name. The classes
write LAMMPS input as text and decode LAMMPS's output arrays with numpy: they
never import LAMMPS, so the model layer can ask them too.

To add a law: one module with a subclass of :class:`BondLaw`, one entry in
:data:`eild_lmp.laws.LAWS`, and its name in the scene's ``[solver] bond_law``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: a strength no bond reaches
HUGE = 1e30


@dataclass
class BondStates:
    """Force state of probed bonds at one step (on this rank).

    Attributes
    ----------
    bond_id : ndarray of int64
    fn : ndarray
        Normal force [N], positive in tension.
    fs : ndarray
        Shear force magnitude [N].
    energy : ndarray
        Strain energy ``0.5 (fn^2/kn + fs^2/ks)`` [J].
    """

    bond_id: np.ndarray
    fn: np.ndarray
    fs: np.ndarray
    energy: np.ndarray

    def __len__(self) -> int:
        return len(self.bond_id)

    @staticmethod
    def empty() -> "BondStates":
        e = np.empty(0)
        return BondStates(np.empty(0, np.int64), e, e.copy(), e.copy())

    def select(self, keep: np.ndarray) -> "BondStates":
        return BondStates(self.bond_id[keep], self.fn[keep], self.fs[keep], self.energy[keep])


@dataclass(frozen=True)
class BreakRows:
    """Breaks as a bond law's break buffer reports them (one rank, one read).

    Attributes
    ----------
    step : ndarray of int64
        Step of each break.
    tag1, tag2 : ndarray of int64
        LAMMPS atom tags of the bonded pair.
    point : ndarray (n, 3)
        Contact point [m], or, for a law that logs another point
        (``logs_contact_point`` False), that point: the engine computes the
        contact point from the atoms and keeps this one where it cannot.
    mode : ndarray of int or None
        1 tensile, 2 shear, when the law reports it.
    fn, fs : ndarray or None
        The force that broke the bond [N] (tension +), when reported.
    """

    step: np.ndarray
    tag1: np.ndarray
    tag2: np.ndarray
    point: np.ndarray
    mode: np.ndarray | None = None
    fn: np.ndarray | None = None
    fs: np.ndarray | None = None


class BondLaw:
    """A bond law as the deck, the engine and the runner see it (subclasses fill every attribute).

    Attributes
    ----------
    name : str
        The scene's ``[solver] bond_law``.
    needs_plugin : bool
        The law is eild-lmp's compiled plugin's.
    keeps_broken_bonds : bool
        A broken bond stays in the bond list as a frictional contact measured from
        its initial distance (so pre-compressed overlaps are never released and contact
        radii need no shrinking); otherwise the pair style takes over from R1 + R2.
    reports_break_state : bool
        The break buffer holds the mode and the force of each break; otherwise a
        reporter evaluates them at the break step (:func:`eild_lmp.lammps.reporters.break_state_reporter`).
    logs_contact_point : bool
        The break buffer holds the contact point of each break.
    needs_every_step : bool
        The engine's hook must run every step (break states are read at the break step).
    energy_sums : str
        ``"plugin"``: the online AE detector leaves its per-step energy sums to the plugin;
        ``"python"``: it sums them itself.
    break_columns : int
        Columns of the break buffer (``store/local``).
    probe_values : str
        Values of ``compute bond/local`` that :meth:`decode_states` reads.
    probe_type_compute : bool
        A second compute (``property/local btype``) gives the bond type of each row.
    mode_rule : str
        How a break's mode is decided (for the run summary).
    """

    name = ""
    needs_plugin = False
    keeps_broken_bonds = False
    reports_break_state = False
    logs_contact_point = False
    needs_every_step = False
    energy_sums = "python"
    break_columns = 0
    probe_values = ""
    probe_type_compute = False
    mode_rule = ""

    # ------------------------------------------------------------------ the deck
    def newton(self) -> str:
        """The ``newton`` line (with a comment saying why)."""
        raise NotImplementedError

    def special_bonds(self) -> str:
        """The ``special_bonds`` line (with a comment)."""
        raise NotImplementedError

    def bond_style(self, brk_every: str = "${brk_every}") -> str:
        """The ``bond_style`` line, with the break log ``brk`` read every ``brk_every`` steps."""
        raise NotImplementedError

    def bond_section(self) -> str:
        """The deck's bond-law block: a comment, the bond style, the coefficients."""
        raise NotImplementedError

    def integrator(self, group: str = "all") -> str:
        """The ``fix nve`` line for the bonded spheres of ``group`` (those not moved rigidly)."""
        raise NotImplementedError

    def break_counters(self, n_bonds: int) -> tuple[str, str, str]:
        """LAMMPS lines defining ``v_broken``, and the load record's extra columns and their titles."""
        raise NotImplementedError

    def coefficient_table(self, kn, ks, fn_max, fs_max, tan_phi) -> tuple[str, np.ndarray, list[str]]:
        """Header comment, rows and formats of one ``bond_coeff`` per bond."""
        raise NotImplementedError

    def resume_keeps(self, word: str, line: str) -> bool:
        """Whether a line of setup.lmp's system part is repeated after ``read_restart`` (law quirks)."""
        return False

    def dump_break_columns(self) -> tuple[str, str]:
        """The break buffer's columns for ``dump local`` in in.eild, and what they are."""
        raise NotImplementedError

    # ------------------------------------------------------------------ reading LAMMPS
    def decode_breaks(self, arr: np.ndarray) -> BreakRows:
        """Breaks from the rows of the break buffer."""
        raise NotImplementedError

    def decode_states(self, arr: np.ndarray, types: np.ndarray | None, kn: np.ndarray, ks: np.ndarray) -> BondStates:
        """Bond states from the rows of the probe compute (``types``: its bond types, if separate)."""
        raise NotImplementedError
