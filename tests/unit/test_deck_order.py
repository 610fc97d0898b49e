"""The data file lists a file's packing in spatial order and keeps every sphere's ID (performance, issue 17)."""

import numpy as np

from eild_lmp.lammps.deck import write_data_file
from eild_lmp.model.packing import read_packing_file, spatial_order
from eild_lmp.plan import make_plan
from eild_lmp.model.specimen import build_specimen
from eild_lmp.scene import load_scene

from ..conftest import INPUTS, SHARED, requires_shared


def _atoms(path):
    lines = path.read_text().splitlines()
    start = lines.index("Atoms # bpm/sphere") + 2
    rows = []
    for line in lines[start:]:
        if not line.strip():
            break
        rows.append([float(v) for v in line.split()])
    a = np.array(rows)
    return a[:, 0].astype(int), a[:, 5:8]


def test_spatial_order_sorts_slabs_then_height_then_depth():
    x = np.array([[3.1, 0.0, 1.0], [0.5, 2.0, 0.0], [0.2, 1.0, 0.0], [3.0, 0.0, 0.0], [0.9, 0.0, 5.0]])
    assert spatial_order(x, 2.0).tolist() == [2, 1, 4, 3, 0]


def _written(scene_file, tmp_path):
    scene = load_scene(scene_file)
    spec = build_specimen(scene)
    path = tmp_path / "specimen.data"
    write_data_file(path, spec, make_plan(scene, spec), "t")
    return spec, _atoms(path)


@requires_shared()
def test_a_file_packing_is_written_in_spatial_order_with_its_ids(tmp_path):
    pk = read_packing_file(SHARED / "small" / "beam_20x60x10.txt")
    assert not pk.spatial  # Yade writes its spheres by decreasing radius
    spec, (ids, pos) = _written(INPUTS / "yade_small" / "yade_small_shape4.toml", tmp_path)
    assert sorted(ids) == list(range(1, spec.packing.n + 1))
    assert ids.tolist() != sorted(ids)
    # every line still holds its own sphere (ID = 0-based index + 1)
    assert np.array_equal(pos, spec.packing.positions[ids - 1])
    slabs = np.floor(pos[:, 0] / (2.0 * spec.packing.radii.min()))
    assert np.all(np.diff(slabs) >= 0)


def test_a_generated_packing_keeps_its_own_order(tmp_path):
    spec, (ids, _) = _written(INPUTS / "three_point_bending_small.toml", tmp_path)
    assert spec.packing.spatial
    assert ids.tolist() == list(range(1, spec.packing.n + 1))
