"""eild-lmp's compiled ``bond_style jcfpm``: Yade's JCFpm, per bond (docs/bond_laws.md)."""

from __future__ import annotations

import numpy as np

from eild_lmp.laws.base import BondLaw, BondStates, BreakRows


class JCFpm(BondLaw):
    """Yade 2023.02a's JCFpm bond: linear normal force from d0, incremental shear, tensile and
    Mohr-Coulomb breaks; a broken bond stays as a frictional contact in compression."""

    name = "jcfpm"
    needs_plugin = True
    keeps_broken_bonds = True
    reports_break_state = True
    logs_contact_point = True
    needs_every_step = False
    energy_sums = "plugin"
    break_columns = 9  # step id1 id2 x y z mode fn fs
    # engpot = strain energy, b1 = Fn (tension +), b2 = |Fs|, stored by the bond, and b10 = the
    # bond type, i.e. which bond: one compute gives the energies and whose they are
    probe_values = "engpot b1 b2 b10"
    probe_type_compute = False
    mode_rule = ("reported by jcfpm: tensile when the stretch exceeds Fn_max/kn, shear when "
                 "|Fs| > Fs_max + Fn tan(phi) (Mohr-Coulomb), as Yade's JCFpm")

    def newton(self) -> str:
        return ("# bonds and pairs newton on: each bond is computed once, by the rank owning its first atom\n"
                "newton          on")

    def special_bonds(self) -> str:
        return ("# bonded pairs never meet through the pair style: a broken jcfpm bond is itself the contact\n"
                "special_bonds   lj/coul 0 1 1")

    def bond_style(self, brk_every: str = "${brk_every}") -> str:
        return f"bond_style      jcfpm store/local brk {brk_every}"

    def bond_section(self) -> str:
        return f"""\
# ---- bond law: eild-lmp's bond_style jcfpm (Yade's JCFpm: Fn = kn (d0 - d), incremental
# shear rotated with the contact, tensile break at Fn_max, Mohr-Coulomb shear break
# |Fs| > Fs_max + Fn tan(phi)); a broken bond stays as a frictional contact in
# compression, measured from d0. One bond type per bond. See docs/bond_laws.md.
{self.bond_style()}
include         ${{deckdir}}/bond_coeffs.lmp
"""

    def integrator(self, group: str = "all") -> str:
        return f"fix             nve {group} nve/sphere"

    def break_counters(self, n_bonds: int) -> tuple[str, str, str]:
        return ("variable        ntens equal f_brk[1]\nvariable        nshear equal f_brk[2]\n"
                "variable        broken equal f_brk[1]+f_brk[2]", " v_ntens v_nshear", " tensile shear")

    def coefficient_table(self, kn, ks, fn_max, fs_max, tan_phi):
        m = len(kn)
        header = (
            "# bond_coeff type kn ks Fn_max Fs_max tan_phi   (eild-lmp's bond_style jcfpm)\n"
            "# kn, ks [N/m]; Fn_max = t A, Fs_max = c A [N]; tan_phi of the friction angle\n"
        )
        tp = np.full(m, float(tan_phi)) if np.ndim(tan_phi) == 0 else np.asarray(tan_phi, float)
        rows = np.column_stack([np.arange(1, m + 1), kn, ks, fn_max, fs_max, tp])
        return header, rows, ["bond_coeff %d"] + ["%.17g"] * 5

    def dump_break_columns(self) -> tuple[str, str]:
        return (" ".join(f"f_brk[{k}]" for k in range(1, 10)),
                "step id1 id2 x y z (contact point) mode (1 tensile, 2 shear) fn fs")

    def decode_breaks(self, arr: np.ndarray) -> BreakRows:
        # step id1 id2 contact point, mode fn fs: all from the bond law
        return BreakRows(step=arr[:, 0].astype(np.int64), tag1=arr[:, 1].astype(np.int64),
                         tag2=arr[:, 2].astype(np.int64), point=arr[:, 3:6], mode=arr[:, 6].astype(int),
                         fn=arr[:, 7], fs=arr[:, 8])

    def decode_states(self, arr, types, kn, ks) -> BondStates:
        bid = arr[:, 3].astype(np.int64) - 1  # one type per bond: type - 1 is the bond id
        return BondStates(bid, arr[:, 1].copy(), arr[:, 2].copy(), arr[:, 0].copy())
