"""The 3-D finite-element tooth between the real flanks of a face-milled pair
(gearpipe.tca.fe_flank, scikit-fem).

References: the flank generation's own surfaces, met by rays (another code path than the one
the mesh is built with); Maxwell–Betti reciprocity of the work-conjugate influence matrix; the
documented disagreement of the slice model with the 3-D tooth (docs/tca.md §2,
benchmarks/bench_fe_flank.py), which a change to either must update.
"""

import numpy as np
import pytest
from iso23509_annex_f import SAMPLE_2  # tests/data

from gearpipe.errors import GearpipeError
from gearpipe.tca.blank import BlankDesign
from gearpipe.tca.face_milled import FaceMilledDesign

pytest.importorskip("skfem")  # the `fe` extra; the test extra installs it


@pytest.fixture(scope="module")
def hypoid():
    """ISO 23509 sample 2 (13/42), 21 face slices."""
    return FaceMilledDesign(BlankDesign.from_depth_factors(**SAMPLE_2["design"]), face_cells=21, profile_points=9)


@pytest.mark.parametrize("member", [0, 1], ids=["pinion", "gear"])
def test_the_meshed_tooth_lies_between_the_flanks_of_one_tooth(hypoid, member):
    # Every vertex of the mesh's two flank faces high on the active flank is a point of that side's
    # generated flank (the ray along the flank's normal meets the tool's envelope at distance
    # 0, solved from the surface's parameters, not from the axial section the mesh was built
    # on); the tooth is thinner than the pitch and thickest at its root.
    from scipy.spatial import cKDTree

    from gearpipe.tca.cutting import rotate
    from gearpipe.tca.fe_flank import _flank, flank_tooth
    from gearpipe.tca.flanks import section_coordinates, section_limits

    n_t = 3
    tooth = flank_tooth(hypoid, member, "drive", (8, 8, n_t))
    i, j, k = tooth.index
    fr = hypoid.frame
    a, axis = fr.axis(member)
    z_teeth = (fr.blank.design.pinion_teeth, fr.blank.design.gear_teeth)[member]
    x = tooth.mesh.p
    z = (x.T - a) @ axis
    r = np.linalg.norm((x.T - a) - np.outer(z, axis), axis=1)
    ell, h = section_coordinates(fr, member, z, r)
    for side, layer in (("drive", 0), ("coast", n_t)):
        flank = _flank(hypoid, member, side)
        bottom, top = section_limits(fr, member, ell, flank.generation.tool.blade.edge_height if member else 0.0)
        # The upper three quarters of the active flank: below, a conjugate pinion's envelope
        # may end (undercut), and the mesh follows the fillet.
        on = np.flatnonzero((k == layer) & (h > bottom + 0.25 * (top - bottom)))
        assert len(on) > 30
        ok = flank.solved
        tree = cKDTree(flank.position[ok])
        # The other flank of this tooth is the generated one turned by some whole pitches.
        turns = [rotate(x[:, on].T - a, axis, -2 * np.pi * m / z_teeth) + a for m in range(z_teeth)]
        points = min(turns, key=lambda p: tree.query(p)[0].max())
        _, near = tree.query(points)
        guess = np.concatenate([flank.parameters[ok][near], np.zeros((len(on), 1))], axis=1)
        hit = flank.generation.solve_ray(points, flank.normal[ok][near], guess)
        assert np.isfinite(hit).all() and np.abs(hit[:, -1]).max() < 1e-9, side
    chord = np.linalg.norm(x[:, k == n_t] - x[:, k == 0], axis=0).reshape(9, 9)
    pitch = 2 * np.pi * r[k == 0].reshape(9, 9) / z_teeth
    assert (chord > 0).all() and (chord < pitch).all()
    assert (np.argmax(chord, axis=1) == 0).all()


@pytest.mark.parametrize("member, low, high", [(0, 1.027, 1.080), (1, 1.083, 1.139)], ids=["pinion", "gear"])
def test_the_slice_model_of_a_hypoid_tooth_against_the_3d_tooth(hypoid, member, low, high):
    # Reference: the 3-D tooth between the real flanks (quadratic tetrahedra, coarse:
    # 16 × 8 × 4 cells; the pinion's ratio is 1.053, 1.069, 1.087 on it and two finer meshes,
    # benchmarks/bench_fe_flank.py). Its influence matrix is work-conjugate, so symmetric and
    # positive definite (Maxwell–Betti). The slice model the loaded flank analysis builds for the
    # same patches (the virtual cylindrical gear's normal section with the real teeth's
    # thicknesses, on the same rigid base, coupled across the face) is positive definite too and
    # gives the stiffness of a uniform approach within 2.5 % of its measured value on this mesh
    # (1.053 pinion, 1.111 gear; docs/tca.md §2 has the finer mesh's): the virtual gears' old
    # thickness (the profile shift alone) moves either out of its band. Independent slices are
    # softer.
    from gearpipe.tca.fe_flank import flank_comparison

    result = flank_comparison(hypoid, "drive", member, (16, 8, 4))
    f = result.face.influence
    np.testing.assert_allclose(f, f.T, rtol=1e-9, atol=1e-9 * np.abs(f).max())
    assert np.linalg.eigvalsh(f).min() > 0
    assert len(result.face.slices) >= 6 and (np.diff(result.face.slices) == 1).all()
    assert np.linalg.eigvalsh((result.coupled + result.coupled.T) / 2).min() > 0
    assert low < result.stiffness_ratio() < high
    assert result.stiffness_ratio(coupled=False) < result.stiffness_ratio()
    # The docs' figure: one panel per tooth, the three models' forces along the line.
    import matplotlib

    matplotlib.use("Agg")
    from gearpipe.tca.figures import flank_comparison_figure

    table = result.to_pandas()
    assert list(table.columns) == ["ell", "slice", "fe", "coupled", "independent"] and len(table) == len(f)
    assert len(flank_comparison_figure({"a": table}).axes) == 1
    with pytest.raises(GearpipeError, match="^comparisons: "):
        flank_comparison_figure({})


@pytest.mark.parametrize(
    "cells, side, match",
    [((0, 8, 4), "drive", r"^cells: "), ((8, 8), "drive", r"^cells: "), ((8, 8, 4), "both", r"^side: ")],
)
def test_bad_tooth_meshes_are_refused_naming_the_key(hypoid, cells, side, match):
    from gearpipe.tca.fe_flank import flank_tooth

    with pytest.raises(GearpipeError, match=match):
        flank_tooth(hypoid, 0, side, cells)
