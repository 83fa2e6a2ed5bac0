"""Bevel and hypoid pairs: crossed-axis cells with the virtual cylindrical pair's physics."""

import math

import numpy as np
import pytest

from gearpipe.errors import GearpipeError
from gearpipe.tca.condense import condense, mesh_groups
from gearpipe.tca.contact import Axis, read_contact_table
from gearpipe.tca.hypoid import (
    BASELINE_EASE_OFF,
    HypoidGeometry,
    baseline_hypoid,
    hypoid_contact,
)
from gearpipe.tca.load_distribution import LoadCase, SolverOptions
from gearpipe.tca.sample_data import HYPOID_MEAN_POINT, HYPOID_PAIR, write_csv

HYPOID = baseline_hypoid(HYPOID_PAIR.pinion_axis, HYPOID_PAIR.gear_axis, HYPOID_MEAN_POINT)
SOLVER = SolverOptions(roll_angles=16, face_cells=12)


def spiral_bevel(z1=15, z2=45, r_m1=0.03, spiral=35.0):
    """A 90° spiral bevel pair with intersecting axes: pinion along z, gear along −y (the sense
    in which it turns when the pinion turns positively), apex at the origin, mean point on the
    pitch line where both pitch cones touch (in the plane of the axes, r_m2 / r_m1 = z2 / z1)."""
    r_m2 = r_m1 * z2 / z1
    point = (0.0, -r_m1, r_m2)
    return HypoidGeometry(
        z1,
        z2,
        Axis((0.0, 0.0, 0.0), (0.0, 0.0, 1.0)),
        Axis((0.0, 0.0, 0.0), (0.0, -1.0, 0.0)),
        point,
        pinion_spiral_angle=spiral,
        face_width=0.015,
        pinion_shift=0.0,
        gear_shift=0.0,
    )


def test_spiral_bevel_reduces_to_the_iso_10300_virtual_gears():
    # Reference: ISO 10300-1 for bevel gears: δ1 + δ2 = Σ = 90°, equal spiral angles, and the
    # virtual cylindrical gears z_v = z / cos δ at the mean normal module.
    b = spiral_bevel()
    assert b.offset == pytest.approx(0.0, abs=1e-15)
    assert math.degrees(b.pitch_angle(0) + b.pitch_angle(1)) == pytest.approx(90.0, abs=1e-9)
    assert math.tan(b.pitch_angle(0)) == pytest.approx(15 / 45, rel=1e-12)
    assert b.gear_spiral_angle == pytest.approx(35.0, abs=1e-9)
    v = b.virtual()
    assert v.pinion_teeth == pytest.approx(15 / math.cos(b.pitch_angle(0)), rel=1e-12)
    assert v.gear_teeth == pytest.approx(45 / math.cos(b.pitch_angle(1)), rel=1e-12)
    assert v.helix_angle == pytest.approx(35.0, abs=1e-9)


def test_baseline_hypoid_geometry():
    # Reference: the baseline data (10/43 teeth, offset 0.0318 m, mean radii 0.048 / 0.168 m)
    # are recovered from the axes and the mean point; equal mean normal module gives
    # cos β_m2 = z2 r_m1 cos β_m1 / (z1 r_m2), and the hypoid pinion spiral angle exceeds the
    # gear's (the offset angle).
    assert HYPOID.offset == pytest.approx(0.0318, rel=1e-12)
    assert HYPOID.mean_radius(0) == pytest.approx(0.048, rel=1e-12)
    assert HYPOID.mean_radius(1) == pytest.approx(0.168, rel=1e-12)
    cos_b2 = 43 * 0.048 * math.cos(math.radians(50.0)) / (10 * 0.168)
    assert HYPOID.gear_spiral_angle == pytest.approx(math.degrees(math.acos(cos_b2)), abs=1e-9)
    assert HYPOID.gear_spiral_angle < HYPOID.pinion_spiral_angle


def test_impossible_hypoid_names_the_parameter():
    with pytest.raises(GearpipeError, match=r"^pinion_spiral_angle: "):
        baseline_hypoid(HYPOID_PAIR.pinion_axis, HYPOID_PAIR.gear_axis, HYPOID_MEAN_POINT, pinion_spiral_angle=10.0)
    with pytest.raises(GearpipeError, match=r"^gear_axis: .*reverse the direction"):
        flipped = Axis(HYPOID_PAIR.gear_axis.point, (0.0, -1.0, 0.0))
        baseline_hypoid(HYPOID_PAIR.pinion_axis, flipped, HYPOID_MEAN_POINT)
    with pytest.raises(GearpipeError, match=r"^face_width: "):
        baseline_hypoid(HYPOID_PAIR.pinion_axis, HYPOID_PAIR.gear_axis, HYPOID_MEAN_POINT, face_width=0.0)


@pytest.fixture(scope="module")
def loads(tmp_path_factory):
    """Condensed tables and groups of the baseline hypoid at two loads, read as the workflow does."""
    out = {}
    folder = tmp_path_factory.mktemp("hypoid")
    for torque in (125.0, 1000.0):
        result = hypoid_contact(HYPOID, LoadCase(torque, modifications=BASELINE_EASE_OFF), solver=SOLVER)
        cells = read_contact_table(write_csv(result.to_pandas(), folder / f"T{torque:g}.csv"), HYPOID_PAIR)
        c = condense(cells, HYPOID_PAIR)
        out[torque] = (result, cells, c, mesh_groups(c, HYPOID_PAIR, torque))
    return out


def test_cells_are_conjugate_and_balance_the_torque_about_the_crossed_axes(loads):
    # Reference: conjugate action, n · (v_p − v_g) = 0, gives λg/λp = N_g/N_p at every cell
    # (Eq. 4), so λgm/λpm = 4.3 (Wang, Lim & Li 2007, §4); the torque balance is about the real pinion axis.
    for torque, (_result, cells, c, _groups) in loads.items():
        n = cells[["nx", "ny", "nz"]].to_numpy()
        r = cells[["rx", "ry", "rz"]].to_numpy()
        jp, jg = np.array([0.0, 0.0, 1.0]), np.array(HYPOID_PAIR.gear_axis.direction)
        ag = np.array(HYPOID_PAIR.gear_axis.point)
        lp = np.einsum("ij,ij->i", n, np.cross(jp, r))
        lg = np.einsum("ij,ij->i", n, np.cross(r - ag, jg))
        np.testing.assert_allclose(lg / lp, 43 / 10, rtol=1e-12)
        np.testing.assert_allclose(c["lambda_g"] / c["lambda_p"], 4.3, rtol=1e-9)
        moment = (cells["f"] * lp).groupby(cells["roll_angle"]).sum()
        np.testing.assert_allclose(moment, torque, rtol=1e-12)


def test_hypoid_trends_with_load(loads):
    # Reference: Wang, Lim & Li (2007), trends of TCA data: with load, k_mm grows and the peak-to-peak of k~
    # shrinks; the unloaded TE (ease-off alone) does not depend on load.
    (_, _, light, g_light), (_, _, heavy, g_heavy) = loads[125.0], loads[1000.0]
    assert g_heavy.k_mm > 1.5 * g_light.k_mm
    pp = lambda x: x.max() - x.min()  # noqa: E731
    assert pp(heavy["k_t"]) < pp(light["k_t"])
    np.testing.assert_array_equal(light["e"], heavy["e"])
    assert (light["n_loaded"] < heavy["n_loaded"]).mean() > 0.5  # the contact pattern spreads


def test_coast_flank_of_the_hypoid_condenses_with_the_same_pair(tmp_path):
    # Reference: the coast load reversed gives positive rotation radii (Eq. 4) with the same
    # conjugacy ratio; its pressure angle is its own.
    hyp = baseline_hypoid(HYPOID_PAIR.pinion_axis, HYPOID_PAIR.gear_axis, HYPOID_MEAN_POINT, coast_pressure_angle=17.0)
    result = hypoid_contact(hyp, LoadCase(200.0, "coast", BASELINE_EASE_OFF), solver=SOLVER)
    c = condense(read_contact_table(write_csv(result.to_pandas(), tmp_path / "coast.csv"), HYPOID_PAIR), HYPOID_PAIR)
    assert (c["lambda_p"] > 0).all()
    np.testing.assert_allclose(c["lambda_g"] / c["lambda_p"], 4.3, rtol=1e-9)


def test_coast_flank_of_the_baseline_hypoid_solves_at_every_load():
    # Regression of the indefinite contact matrix (the Weber–Banaschek term went negative for
    # a sliver cell at the end of the path, whose first iterate carried a large line load):
    # at the config's resolution the coast flank solves at all four loads, with loads ≥ 0 and
    # the moments about the real pinion axis equal to the torque (Eq. 4), and stiffens with load.
    k_mm = []
    for torque in (125.0, 200.0, 500.0, 1000.0):
        result = hypoid_contact(
            HYPOID, LoadCase(torque, "coast", BASELINE_EASE_OFF), solver=SolverOptions(roll_angles=64, face_cells=24)
        )
        cells = result.cells
        assert (cells["f"] >= 0).all()
        n, r = cells[["nx", "ny", "nz"]].to_numpy(), cells[["rx", "ry", "rz"]].to_numpy()
        lp = np.einsum("ij,ij->i", n, np.cross([0.0, 0.0, 1.0], r))
        np.testing.assert_allclose((cells["f"] * lp).groupby(cells["roll_angle"]).sum(), torque, rtol=1e-12)
        k_mm.append(result.per_roll_angle["k_m"].mean())
    assert np.all(np.diff(k_mm) > 0)


def test_spiral_bevel_rotation_radius_at_the_mean_point():
    # Reference: for a spiral bevel pair at the pitch point the flank normal has the
    # tangential component cos α_n cos β_m, so λp = r_m1 cos α_n cos β_m and λg = r_m2 cos α_n
    # cos β_m (closed form); the loaded cells spread about the mean point, so the condensed
    # means are within a few per cent of it, with λgm/λpm = z2/z1 exactly.
    b = spiral_bevel()
    n = b.design_normal("drive")
    p = np.asarray(b.mean_point)
    expected = 0.03 * math.cos(math.radians(20.0)) * math.cos(math.radians(35.0))
    assert n @ np.cross([0.0, 0.0, 1.0], p) == pytest.approx(expected, rel=1e-12)
    result = hypoid_contact(b, LoadCase(100.0, modifications=BASELINE_EASE_OFF), solver=SOLVER)
    pair = b.gear_pair(1e-3, 1e-2, 20e-6, 0.03)
    cells = result.to_pandas()
    lp = np.einsum(
        "ij,ij->i",
        cells[["nx", "ny", "nz"]].to_numpy(),
        np.cross([0.0, 0.0, 1.0], cells[["rx", "ry", "rz"]].to_numpy()),
    )
    mean_arm = (cells["f"] * lp).sum() / cells["f"].sum()
    assert mean_arm == pytest.approx(expected, rel=0.05)
    assert pair.gear_teeth / pair.pinion_teeth == 3
