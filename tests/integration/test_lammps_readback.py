"""The per-bond coefficients LAMMPS holds are exactly the computed ones."""

import numpy as np
import pytest

from eild_lmp.lammps import runtime as rt
from eild_lmp.run.runner import write_deck_dir
from eild_lmp.model.specimen import build_specimen


@pytest.fixture(scope="module")
def bpm_scene(small_scene):
    return small_scene.with_updates({"solver": {"bond_law": "bpm_rotational"}})


@pytest.fixture(scope="module")
def deck(bpm_scene, tmp_path_factory):
    out = tmp_path_factory.mktemp("deck") / "small"
    write_deck_dir(bpm_scene, out)
    return out


def test_coefficients_and_topology_read_back_exactly(bpm_scene, deck, tmp_path):
    """bpm/rotational: the per-type arrays in a binary restart are the exact doubles."""
    spec = build_specimen(bpm_scene)
    lmp = rt.new_lammps(world=rt.mpi().COMM_SELF, args=["-var", "deckdir", str(deck / "deck"),
                                                          "-var", "outdir", str(tmp_path)])
    try:
        lmp.file(str(deck / "deck" / "setup.lmp"))
        lm = rt.lammps_module()
        lmp.command("compute bt all property/local btype batom1 batom2")
        lmp.command("run 0")
        rows = lmp.extract_compute("bt", lm.LMP_STYLE_LOCAL, lm.LMP_SIZE_ROWS)
        arr = np.array(lmp.numpy.extract_compute("bt", lm.LMP_STYLE_LOCAL, lm.LMP_TYPE_ARRAY))[:rows]
        restart = tmp_path / "state.restart"
        lmp.command(f"write_restart {restart}")
    finally:
        lmp.close()
    b = spec.bonds
    # one bond type per bond: type k+1 joins exactly bond k's atoms
    order = np.argsort(arr[:, 0])
    t, a1, a2 = arr[order].T.astype(np.int64)
    assert np.array_equal(t, np.arange(1, len(b) + 1))
    assert np.array_equal(np.minimum(a1, a2) - 1, b.id1)
    assert np.array_equal(np.maximum(a1, a2) - 1, b.id2)
    # bpm/rotational writes its per-type arrays Kr, Ks, ..., Fcr, Fcs as raw doubles
    data = restart.read_bytes()
    for name, arr_ in (("kn", b.kn), ("ks", b.ks), ("fn_max", b.fn_max), ("fs_max", b.fs_max)):
        assert np.ascontiguousarray(arr_, dtype="<f8").tobytes() in data, name


def test_deck_is_human_readable(deck):
    setup = (deck / "deck" / "setup.lmp").read_text()
    main = (deck / "deck" / "in.eild").read_text()
    assert "bpm/rotational smooth no" in setup and "damping/cundall 0.2 0.2" in setup
    # the stock bond law with the plugin's loaders (smooth cylinders here) and its force carry
    assert "eild/wall/polygon" in setup and " circle" in setup and "eild/carry" in setup
    assert "include         ${deckdir}/setup.lmp" in main and "run " in main
    coeff_lines = [l for l in (deck / "deck" / "bond_coeffs.lmp").read_text().splitlines() if l.startswith("bond_coeff")]
    spec_bonds = sum(1 for _ in open(deck / "bonds.csv")) - 1
    assert len(coeff_lines) == spec_bonds
