"""The LAMMPS deck: a data file and human-readable input scripts.

A deck directory holds

``specimen.data``
    Spheres (contact diameter, density) and bonds, one bond type per bond.
``bond_coeffs.lmp``
    One ``bond_coeff`` line per bond with its exact coefficients (``%.17g``).
``setup.lmp``
    Everything up to the loading run: system, bond law, contacts, loaders,
    integration, measurements and the stop rule (``fix halt``).
``in.eild``
    ``setup.lmp`` plus the output dumps and the loading run. From the run (or
    deck) directory, ``lmp -in deck/in.eild`` runs the whole test by itself.
``resume.lmp``
    The system from a checkpoint's restart file plus setup.lmp's run part.

The eild-lmp runner executes ``setup.lmp`` and the same ``run`` commands as
``in.eild`` through the ``lammps`` Python module; it only adds its reporters
(a ``fix external`` callback) on top, so both paths compute the same physics.

Index variables at the top of ``setup.lmp`` can be overridden with
``lmp -var NAME VALUE``: ``deckdir`` (where the deck files are), ``outdir``
(where outputs go) and ``brk_every`` (the breakage buffer interval).
"""

from __future__ import annotations

import datetime as _dt
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from eild_lmp import __version__
from eild_lmp._io import write_rows
from eild_lmp.laws import HUGE
from eild_lmp.plan import RunPlan, elastic_zone_bonds
from eild_lmp.model.packing import spatial_order
from eild_lmp.scene import Scene
from eild_lmp.model.specimen import Specimen

#: LAMMPS atom type of the specimen's spheres
SPHERE_TYPE = 1
#: checkpoints fall on multiples of this many steps, where the neighbour lists are built anyway
CHECKPOINT_GRAIN = 1000
#: where setup.lmp's system part ends and its run part (loaders, integration, outputs) begins
RUN_PART_MARK = "# ==== run part: everything below is also in resume.lmp"


def _g(v: float) -> str:
    """Exact, locale-free float text for LAMMPS."""
    return repr(float(v))


@dataclass(frozen=True)
class DeckFiles:
    """Paths of a written deck."""

    directory: Path
    data: Path
    coeffs: Path
    setup: Path
    main: Path
    resume: Path


def damping_fix(group: str, plan: RunPlan) -> str:
    """The local damping fix: LAMMPS's ``damping/cundall`` (sign of f v with the half-step
    velocity) or the plugin's ``eild/damping`` (Yade's sign of a (v + dt a / 2))."""
    style = "damping/cundall" if plan.damping_velocity == "half_step" else "eild/damping"
    return f"fix             damp {group} {style} {_g(plan.damping)} {_g(plan.damping)}"


def write_data_file(path: Path, specimen: Specimen, plan: RunPlan, title: str) -> None:
    """Write ``specimen.data`` (atom style bpm/sphere, one bond type per bond)."""
    p = specimen.packing
    n, m = p.n, specimen.n_bonds
    s = specimen.contact_shrink
    lo, hi = plan.box_lo, plan.box_hi
    ids = np.arange(1, n + 1)
    # contact diameter with a density that keeps the true mass
    diam = 2.0 * specimen.contact_radii
    dens = np.full(n, specimen.density / s**3)
    # LAMMPS keeps a rank's atoms in the order it reads them, and the bond loop runs over them in
    # that order: a file's packing (Yade's is sorted by radius) is listed in spatial order, its
    # atom IDs (the sphere indices) unchanged (measured: 10-20 % of the loop on Yade's beams)
    order = slice(None) if p.spatial else spatial_order(p.positions, 2.0 * float(p.radii.min()))
    with open(path, "w", encoding="ascii") as f:
        f.write(f"LAMMPS data file: {title} (eild-lmp {__version__})\n\n")
        f.write(f"{n} atoms\n{m} bonds\n1 atom types\n{m} bond types\n\n")
        for k, axis in enumerate("xyz"):
            f.write(f"{_g(lo[k])} {_g(hi[k])} {axis}lo {axis}hi\n")
        f.write("\nAtoms # bpm/sphere\n\n")
        write_rows(
            f,
            np.column_stack([ids, np.ones(n), np.full(n, SPHERE_TYPE), diam, dens, p.positions])[order],
            ["%d", "%d", "%d", "%.17g", "%.17g", "%.17g", "%.17g", "%.17g"],
        )
        f.write("\nBonds\n\n")
        b = specimen.bonds
        write_rows(f, np.column_stack([np.arange(1, m + 1), np.arange(1, m + 1), b.id1 + 1, b.id2 + 1]), "%d")


def write_bond_coeffs(path: Path, specimen: Specimen, plan: RunPlan) -> None:
    """Write one ``bond_coeff`` per bond for the chosen bond law.

    The bonds of an elastic zone near the loaders get strengths no force reaches
    (:func:`eild_lmp.plan.elastic_zone_bonds`); ``bonds.csv`` keeps their true ones.
    """
    b = specimen.bonds
    fn_max, fs_max = b.fn_max, b.fs_max
    zone = elastic_zone_bonds(specimen, plan)
    if len(zone):
        fn_max, fs_max = fn_max.copy(), fs_max.copy()
        fn_max[zone] = fs_max[zone] = HUGE
    header, rows, fmt = plan.law.coefficient_table(b.kn, b.ks, fn_max, fs_max, plan.tan_phi)
    with open(path, "w", encoding="ascii") as f:
        f.write(header)
        if len(zone):
            f.write(f"# {len(zone)} bonds within {plan.elastic_zone_radius * 1e3:.6g} mm of a loader's contact line "
                    f"stay elastic: strengths {HUGE:g}\n")
        write_rows(f, rows, fmt)


def setup_script(scene: Scene, specimen: Specimen, plan: RunPlan) -> str:
    """The text of ``setup.lmp``."""
    re = plan.record_every
    n_bonds = specimen.n_bonds
    law = plan.law
    # the loaders are the plugin's (fix eild/wall/polygon), whatever the bond law
    from eild_lmp.lammps.plugin import plugin_path

    plugin = (
        f"variable        plugin index {plugin_path()}\n"
        "plugin          load ${plugin}\n"
    )
    test = plan.loading
    newton, special, integrate = law.newton(), law.special_bonds(), law.integrator(test.integrate_group(plan))
    damping = damping_fix(test.integrate_group(plan), plan)
    rec_cols, rec_titles = test.record_columns(plan)
    stop_below = (f"variable        below equal (v_peak>0)&&(f_smooth<{_g(plan.stop_fraction)}*v_peak)"
                  f"&&(v_broken-max(f_brkpeak)>={plan.min_breaks})")
    travel = test.stop_travel_factor
    if travel:
        # a test whose residual load can stay above the fraction (confined compression) also stops on the travel
        stop_below = (f"""# or the platen has travelled {travel:g} times as far as it had at the smoothed peak
variable        deflatpk equal v_defl*v_smfull*(f_smooth>=v_peak)
fix             deflpeak all vector {plan.record_every} v_deflatpk
""" + stop_below.replace("variable        below equal (v_peak>0)&&(", "variable        below equal (v_peak>0)&&((")
                      + f")||((max(f_deflpeak)>0)&&(v_defl>{_g(travel)}*max(f_deflpeak)))")
    counts, rec_extra, rec_title = law.break_counters(n_bonds)
    carry = ("# ---- the forces of the last step carried over a new run command (a checkpoint, the post-peak\n"
             "# steps, a resume), and neighbour lists built at every checkpoint step, so that splitting the run\n"
             "# there changes nothing; it must be the last fix defined\n"
             f"fix             carry all eild/carry rebuild {CHECKPOINT_GRAIN}\n")
    return f"""\
# eild-lmp {__version__}: deck of scene '{scene.name}', written {_dt.datetime.now().isoformat(timespec='seconds')}
# {scene.description}
# Units SI (m, kg, s, N). Axes: x along the beam, y its thickness, z up;
# the piston moves towards -z. {specimen.n_particles} spheres, {n_bonds} bonds.
# Override with `lmp -var NAME VALUE`:
variable        deckdir index deck
variable        outdir index .
variable        brk_every index {re}
{plugin}
units           si
dimension       3
boundary        f f f
atom_style      bpm/sphere
# no atom sorting: the packing is written in spatial order and a bonded solid barely moves, and a
# sort at the start of every run command (a checkpoint, the post-peak steps, a resumed run) would
# change the order forces are summed in
atom_modify     map array sort 0 0.0
{newton}
comm_modify     vel yes cutoff {_g(plan.comm_cutoff)}
{special}
read_data       ${{deckdir}}/specimen.data
neighbor        {_g(plan.skin)} bin
neigh_modify    every 1 delay 0 check yes
timestep        {_g(plan.dt)}

{law.bond_section()}
# ---- sphere-sphere contacts: linear spring kn = E r_mean, Coulomb friction tan(phi)
pair_style      granular
pair_coeff      * * hooke {_g(plan.contact_kn)} 0.0 tangential linear_history {_g(plan.contact_kt)} 0.0 {_g(plan.contact_mu)} damping mass_velocity{_resistance(plan)}
{test.system_section(specimen, plan)}{RUN_PART_MARK}
{test.deck_section(specimen, plan)}
# ---- integration with local non-viscous damping on forces and torques (Yade's NewtonIntegrator)
{integrate}
{damping}

# ---- measurements: load on the moving loader, displacement (deflection) = its travel
{counts}
variable        load equal v_pload
variable        defl equal {test.displacement(plan)}
variable        t equal time
fix             rec all ave/time {re} 1 {re} v_t v_defl v_load{rec_cols} v_broken{rec_extra} file ${{outdir}}/load.raw title2 "# step time_s deflection_m load_N{rec_titles} broken{rec_title}"

# ---- stop rule: the load averaged over {plan.smooth_records} records ({plan.smoothing_window * 1e6:.4g} us,
# about one flexural period) stays below {plan.stop_fraction} of its peak for {plan.persist_records} records,
# with at least {plan.min_breaks} break(s) since that peak (a drop without new damage, e.g. while the
# loaders seat, does not stop the test). `abort` is set by the eild-lmp runner's stability guard.
fix             smooth all ave/time {re} 1 {re} v_load ave window {plan.smooth_records}
variable        smfull equal step>={plan.stop_armed_step}
variable        smgated equal f_smooth*v_smfull
fix             smpeak all vector {re} v_smgated
variable        peak equal max(f_smpeak)
# broken count when the smoothed load last set its peak (broken bonds only ever increase)
variable        brkatpk equal v_broken*v_smfull*(f_smooth>=v_peak)
fix             brkpeak all vector {re} v_brkatpk
{stop_below}
fix             persist all ave/time {re} 1 {re} v_below ave window {plan.persist_records}
variable        abort internal 0
variable        stopnow equal (f_persist>0.999)||(v_abort>0)
fix             halt all halt {re} v_stopnow > 0.5 error continue message yes

{carry}
thermo          {max(re, 1000)}
thermo_style    custom step time v_defl v_load v_broken ke
thermo_modify   lost error norm no flush yes
# Nothing reads LAMMPS's global potential energy or pressure (the AE takes each bond's
# energy from the bond style). While their thermo computes exist, every fix that evaluates
# a variable (fix move variable at every step, fix ave/time) makes them due at its next
# step, and LAMMPS then tallies the energy and virial of every bond and contact on that step.
# Define `compute thermo_pe all pe` and `compute thermo_press all pressure thermo_temp`
# again before printing pe or press.
uncompute       thermo_pe
uncompute       thermo_press
"""


def _resistance(plan: RunPlan) -> str:
    """The contacts' rolling and twisting terms of ``pair_coeff`` ("" without them: JCFpm's contacts)."""
    out = ""
    if plan.contact_roll_mu > 0:
        out += f" rolling sds {_g(plan.contact_roll_k)} 0.0 {_g(plan.contact_roll_mu)}"
    if plan.contact_twist:
        out += " twisting marshall"
    return out


def resume_script(setup_text: str, plan: RunPlan) -> str:
    """``resume.lmp``: the system from a restart file, then setup.lmp's run part.

    Everything a restart file holds (atoms, bonds and their coefficients and
    state, special bonds, the time step, per-atom contact histories) is read
    back; what it does not hold (regions, fixes, computes, variables,
    neighbour and communication settings), and the pair style, are defined
    again exactly as in setup.lmp.
    """
    head, run_part = setup_text.split(RUN_PART_MARK, 1)
    first, after = [], []
    for line in head.splitlines():
        word = line.split(maxsplit=1)[0] if line.strip() else ""
        if word in ("variable", "plugin"):
            first.append(line)
        elif word in ("comm_modify", "neighbor", "neigh_modify", "pair_style", "pair_coeff"):
            # the pair style is defined again: read back from a restart, pair granular's
            # cutoff came out wrong (834 m) in LAMMPS 22 Jul 2025
            after.append(line)
        elif plan.law.resume_keeps(word, line):
            after.append(line)
    return "\n".join(
        ["# eild-lmp: continue a checkpointed run (`eild-lmp resume RUN_DIR` does this)", *first,
         "variable        restart index checkpoint/restart.lmp",
         "read_restart    ${restart}", *after, RUN_PART_MARK]
    ) + run_part.replace("file ${outdir}/load.raw", "append ${outdir}/load.raw")


TRAJ_COLUMNS = "id type radius x y z vx vy vz"


def final_frame_command(path: str) -> str:
    """The LAMMPS command appending the current state to the trajectory ``path``.

    The periodic dump misses the end of the run (the peak and the rupture come
    after its last multiple): the run ends with this frame. Undump ``traj``
    first, so its buffered frames are on disk before this one.
    """
    return (f"write_dump all custom {path} {TRAJ_COLUMNS} "
            "modify sort id format float %.10g append yes")


def main_script(scene: Scene, plan: RunPlan) -> str:
    """The text of ``in.eild``."""
    brk_cols, brk_note = plan.law.dump_break_columns()
    dump = ""
    if scene.output.dump_every:
        dump = (
            f"dump            traj all custom {scene.output.dump_every} ${{outdir}}/traj.lammpstrj "
            f"{TRAJ_COLUMNS}\n"
            "dump_modify     traj sort id format float %.10g\n"
        )
        final = (
            "# the last state, unless the last step is a multiple of the dump interval\n"
            "undump          traj\n"
            f'if "$(step%{scene.output.dump_every}) != 0" then &\n'
            f'  "{final_frame_command("${outdir}/traj.lammpstrj")}"\n'
        )
    else:
        final = ""
    return f"""\
# eild-lmp {__version__}: run the {plan.test.replace("_", " ")} test of scene '{scene.name}'.
# From the run directory:  lmp -in deck/in.eild
# (or lmp -var deckdir PATH -var outdir PATH -in PATH/in.eild; add -var plugin
#  PATH/_jcfpm*.so if eild-lmp's plugin moved)
variable        deckdir index deck
include         ${{deckdir}}/setup.lmp

# broken bonds: {brk_note}
dump            brk all local ${{brk_every}} ${{outdir}}/breaks.raw {brk_cols}
dump_modify     brk header no
{dump}
# loading until the stop rule, at most {plan.max_steps} steps (maximum deflection)
run             {plan.max_steps} upto
unfix           halt
# {plan.post_steps} more steps so that acoustic-emission windows opened near the end close
run             {plan.post_steps}
{final}"""


def write_deck(scene: Scene, specimen: Specimen, plan: RunPlan, directory: str | Path) -> DeckFiles:
    """Write the four deck files into ``directory`` (created if needed).

    Returns
    -------
    DeckFiles
        Paths of the written files.
    """
    d = Path(directory)
    d.mkdir(parents=True, exist_ok=True)
    files = DeckFiles(
        directory=d,
        data=d / "specimen.data",
        coeffs=d / "bond_coeffs.lmp",
        setup=d / "setup.lmp",
        main=d / "in.eild",
        resume=d / "resume.lmp",
    )
    write_data_file(files.data, specimen, plan, scene.name)
    write_bond_coeffs(files.coeffs, specimen, plan)
    setup = setup_script(scene, specimen, plan)
    files.setup.write_text(setup, encoding="utf-8")
    files.resume.write_text(resume_script(setup, plan), encoding="utf-8")
    files.main.write_text(main_script(scene, plan), encoding="utf-8")
    return files
