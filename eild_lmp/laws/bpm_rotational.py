"""Stock LAMMPS ``bond_style bpm/rotational``, brittle, one bond type per bond (docs/bond_laws.md)."""

from __future__ import annotations

import numpy as np

from eild_lmp.laws.base import HUGE, BondLaw, BondStates, BreakRows


class BpmRotational(BondLaw):
    """The BPM package's rotational bond with JCFpm's stiffnesses and strengths; its combined break
    rule ``Fr/Fcr + |Fs|/Fcs >= 1`` is not Mohr-Coulomb, and a broken bond is removed."""

    name = "bpm_rotational"
    needs_plugin = False
    keeps_broken_bonds = False
    reports_break_state = False
    logs_contact_point = False  # it logs the pair's centre of mass
    needs_every_step = True  # the break state is evaluated at the break step
    energy_sums = "python"
    break_columns = 6  # step id1 id2 x y z (centre of mass)
    # dx dy dz = x1 - x2, b5..b7 = bond force on atom 1 (normal + shear); the bond type of each row
    # comes from a second compute
    probe_values = "dx dy dz b5 b6 b7"
    probe_type_compute = True
    mode_rule = ("bpm_rotational breaks on Fr/Fcr + |Fs|/Fcs >= 1; a break is 'tensile' when Fr/Fcr >= "
                 "|Fs|/Fcs in the force state that broke it (evaluated at the break step)")

    def newton(self) -> str:
        return ("# bonds stored on both atoms so every rank sees a break; pair contacts newton on\n"
                "newton          on off")

    def special_bonds(self) -> str:
        return ("# bonded pairs exchange no pair force; coul 1 keeps them in the neighbour list\n"
                "special_bonds   lj 0 1 1 coul 1 1 1")

    def bond_style(self, brk_every: str = "${brk_every}") -> str:
        return f"bond_style      bpm/rotational smooth no store/local brk {brk_every} time id1 id2 x y z"

    def bond_section(self) -> str:
        return f"""\
# ---- bond law: stock bpm/rotational, brittle (smooth no), one bond type per bond.
# Break rule (LAMMPS): Fr/Fcr + |Fs|/Fcs >= 1 with Fr > 0 in tension. It equals
# JCFpm's Mohr-Coulomb only when tan(phi) = Fcs/Fcr; see docs/bond_laws.md.
# A broken bond is removed; the pair then interacts by the contact law below.
{self.bond_style()}
include         ${{deckdir}}/bond_coeffs.lmp
"""

    def integrator(self, group: str = "all") -> str:
        return f"fix             nve {group} nve/bpm/sphere"

    def break_counters(self, n_bonds: int) -> tuple[str, str, str]:
        return (f"compute         nbond all nbond/atom\ncompute         nbsum all reduce sum c_nbond\n"
                f"variable        broken equal {n_bonds}-c_nbsum/2", "", "")

    def coefficient_table(self, kn, ks, fn_max, fs_max, tan_phi):
        m = len(kn)
        header = (
            "# bond_coeff type Kr Ks Kt Kb Fcr Fcs Tct Tcb gnorm gslide groll gtwist\n"
            "# Kr = kn, Ks = ks [N/m]; Fcr = Fn_max = t A, Fcs = Fs_max = c A [N];\n"
            "# no bending/twisting stiffness, no viscous bond damping (JCFpm has none)\n"
        )
        z = np.zeros(m)
        big = np.full(m, HUGE)
        rows = np.column_stack([np.arange(1, m + 1), kn, ks, z, z, fn_max, fs_max, big, big, z, z, z, z])
        return header, rows, ["bond_coeff %d"] + ["%.17g"] * 12

    def resume_keeps(self, word: str, line: str) -> bool:
        # bpm/rotational creates its store/local log only in the bond_style command; the
        # reference states come back from the restart with its history fix
        return word == "bond_style" or "bond_coeffs.lmp" in line

    def dump_break_columns(self) -> tuple[str, str]:
        return (" ".join(f"f_brk[{k}]" for k in range(1, 7)),
                "step id1 id2 x y z (x y z = centre of mass of the pair)")

    def decode_breaks(self, arr: np.ndarray) -> BreakRows:
        # step id1 id2 x y z (centre of mass): the engine computes the contact point
        return BreakRows(step=arr[:, 0].astype(np.int64), tag1=arr[:, 1].astype(np.int64),
                         tag2=arr[:, 2].astype(np.int64), point=arr[:, 3:6])

    def decode_states(self, arr, types, kn, ks) -> BondStates:
        bid = types.astype(np.int64) - 1
        d = arr[:, 0:3]
        f = arr[:, 3:6]
        inv = 1.0 / np.sqrt(np.einsum("ij,ij->i", d, d))
        fdot = np.einsum("ij,ij->i", f, d) * inv
        fn = -fdot  # in tension the force on atom 1 points to atom 2, along -d
        fs2 = np.maximum(np.einsum("ij,ij->i", f, f) - fdot * fdot, 0.0)
        energy = 0.5 * (fn * fn / kn[bid] + fs2 / ks[bid])
        return BondStates(bid, fn, np.sqrt(fs2), energy)
