"""The resource guard: estimates from the scene alone, conservative against built specimens."""

import pytest

from eild_lmp.errors import InputError
from eild_lmp.model.resources import check_resources, estimate_resources
from eild_lmp.model.specimen import build_specimen
from eild_lmp.scene import load_scene, merge_updates, scene_from_dict

from ..conftest import SMALL_SCENE


def _scaled(scene, f):
    s = scene.specimen
    return scene_from_dict(merge_updates(scene.to_toml_dict(), {"specimen": {
        "length_mm": s.length_mm * f, "height_mm": s.height_mm * f, "depth_mm": s.depth_mm * f}}))


@pytest.mark.parametrize("packing", ["dense", "yade_like"])
def test_sphere_and_bond_counts_bound_the_built_specimen(packing):
    scene = scene_from_dict(merge_updates(load_scene(SMALL_SCENE).to_toml_dict(),
                                          {"specimen": {"packing": packing}}))
    scene = _scaled(scene, 1.5)
    est = estimate_resources(scene)
    sp = build_specimen(scene)
    n, nb = len(sp.packing.radii), len(sp.bonds.id1)
    # at most 5 % under (its job is to be safe), at most 40 % over
    assert 0.95 * n <= est.n_particles <= 1.4 * n, (est.n_particles, n)
    assert est.n_bonds >= nb


def test_memory_and_time_grow_with_the_specimen_and_split_over_ranks():
    scene = load_scene(SMALL_SCENE)
    small, big = estimate_resources(scene), estimate_resources(_scaled(scene, 4.0))
    assert big.n_particles > 50 * small.n_particles
    assert big.memory_mb > small.memory_mb and big.run_time_s > small.run_time_s
    two = estimate_resources(_scaled(scene, 4.0), n_ranks=2)
    assert two.run_time_s == pytest.approx(big.run_time_s / 2)
    assert two.run_time_max_s >= two.run_time_s


def test_a_scene_beyond_the_memory_limit_is_refused_with_the_estimate_and_the_limit():
    scene = load_scene(SMALL_SCENE)
    check_resources(scene, limit_mb=10_000)  # fits
    with pytest.raises(InputError, match=r"needs about [\d,]+ spheres and up to .* this machine has 100 MB"):
        check_resources(scene, limit_mb=100, source="small.toml")


def test_a_packing_file_is_counted(tmp_path):
    p = tmp_path / "pack.txt"
    p.write_text("# x y z r\n" + "".join(f"{i * 0.004} 0 0 0.0015\n" for i in range(7)))
    data = merge_updates(load_scene(SMALL_SCENE).to_toml_dict(), {"specimen": {"packing_file": str(p)}})
    assert estimate_resources(scene_from_dict(data)).n_particles == 7
