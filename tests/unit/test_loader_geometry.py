"""The polygonal loader's geometry in Python: where a bearing pad sits (the plugin builds the same)."""

import numpy as np
import pytest

RL, R, NSEG = 5e-3, 1.5e-3, 20


def test_the_python_geometry_places_a_pad_as_the_plugin_builds_it():
    from eild_lmp.loadings.beam_geometry import polygon_clearance, polygon_vertices

    v = polygon_vertices(0.0, 0.0, RL, NSEG, pad=4e-3)
    assert len(v) == NSEG + 2
    top = v[np.isclose(v[:, 1], RL)]
    assert sorted(top[:, 0]) == pytest.approx([-2e-3, 2e-3])
    # a sphere resting on the flat face just touches it
    assert polygon_clearance(np.array([1.5e-3]), np.array([RL + R]), np.array([R]), v)[0] == pytest.approx(0.0, abs=1e-12)
