"""Load distribution of the LTCA, the tables it writes, and its validation against theory and ISO 6336-1."""

import math

import numpy as np
import pandas as pd
import pytest

from gearpipe.tca.compliance import (
    ComplianceOptions,
    hertz_compliance,
    tooth_compliance,
)
from gearpipe.tca.condense import condense
from gearpipe.tca.contact import read_contact_table
from gearpipe.tca.geometry import FlankModifications, GearPairGeometry, Misalignment
from gearpipe.tca.load_distribution import (
    LoadCase,
    SolverOptions,
    contact_pair,
    loaded_contact,
)
from gearpipe.tca.sample_data import write_csv

SPUR = GearPairGeometry(20, 40, 3e-3)
COARSE = SolverOptions(roll_angles=32, face_cells=6)


def torque_for(geom, line_load):
    """Pinion torque giving the nominal load ``line_load`` [N/m] per unit face width."""
    return line_load * geom.face_width * geom.base_radii[0] * math.cos(geom.base_helix_angle)


def pp(x):
    return float(np.max(x) - np.min(x))


@pytest.fixture(scope="module")
def spur():
    return loaded_contact(SPUR, LoadCase(torque_for(SPUR, 300e3)), solver=COARSE)


def test_unmodified_spur_table_condenses_to_the_base_radii(spur, tmp_path):
    # Reference: involute kinematics. Unmodified conjugate flanks have no kinematic error; the
    # line of action is tangent to both base circles, so λp, λg are the base radii.
    pair = contact_pair(SPUR, 2e-3, 1.6e-2, 20e-6, 0.03)
    cells = read_contact_table(write_csv(spur.to_pandas(), tmp_path / "spur.csv"), pair)
    assert np.all(cells["e_unloaded"] == 0.0)
    c = condense(cells, pair)
    np.testing.assert_allclose(c["lambda_p"], SPUR.base_radii[0], rtol=1e-12)
    np.testing.assert_allclose(c["lambda_g"], SPUR.base_radii[1], rtol=1e-12)
    np.testing.assert_allclose(c["k_m"], spur.per_roll_angle["k_m"], rtol=1e-12)


def test_torque_balance_and_complementarity(spur):
    # Reference: the conditions of the load distribution themselves, checked on the output:
    # Σ f λp = T at every roll angle and f ≥ 0.
    df = spur.cells
    torque = df.groupby("roll_angle")["f"].sum() * SPUR.base_radii[0]
    np.testing.assert_allclose(torque, spur.load_case.pinion_torque, rtol=1e-12)
    assert (df["f"] >= 0).all()


def test_single_pair_zone_carries_all_double_pair_zone_shares_by_compliance(spur):
    # Reference: compatibility worked out by hand for an unmodified spur pair (uniform load
    # across the face): each tooth pair in contact deflects by the common approach,
    # δ = q (c_pinion(s) + c_gear(a sin α_wt − s) + c_Hertz(s, q)) with q its load per unit
    # face width, from the compliance functions directly (no influence matrix, no solver); in
    # the single-pair zone q = F/b. The single-pair fraction of the cycle is 2 − εα.
    df, per = spur.cells, spur.per_roll_angle
    b, L = SPUR.face_width, SPUR.line_of_action_length
    F = spur.load_case.pinion_torque / SPUR.base_radii[0]
    single = 0
    for (angle, _), g in df.groupby(["roll_angle", "pair"]):
        s, q = g["s"].iloc[0], g["f"].sum() / b
        approach = per.set_index("roll_angle").loc[angle, "e_loaded"]
        n_pairs = df[df["roll_angle"] == angle]["pair"].nunique()
        if n_pairs == 1:
            single += 1
            assert q * b == pytest.approx(F, rel=1e-12)
        delta = q * (tooth_compliance(SPUR, 0, s) + tooth_compliance(SPUR, 1, L - s) + hertz_compliance(SPUR, s, q))
        assert delta == pytest.approx(approach, rel=1e-8)
    assert abs(single / COARSE.roll_angles - (2 - SPUR.transverse_contact_ratio)) <= 1.0 / COARSE.roll_angles


#: ISO 6336-1:2006 method B, Eq. (11): q' = 1/c'th [mm µm/N] = C1 + C2/zn1 + ... (Table 4).
ISO_C = (0.04723, 0.15551, 0.25791, -0.00635, -0.11654, -0.00193, -0.24188, 0.00529, 0.00182)


def iso_stiffness(g):
    """c' and cγα [N/(mm µm)] of ISO 6336-1 method B for solid steel gears (C_R = 1)."""
    zn1, zn2 = (z / math.cos(g.beta) ** 3 for z in g.teeth)
    x1, x2 = g.shifts
    c = ISO_C
    q = (
        c[0]
        + c[1] / zn1
        + c[2] / zn2
        + c[3] * x1
        + c[4] * x1 / zn1
        + c[5] * x2
        + c[6] * x2 / zn2
        + c[7] * x1**2
        + c[8] * x2**2
    )
    c_b = (1 + 0.5 * (1.2 - g.dedendum_factor)) * (1 - 0.02 * (20 - g.normal_pressure_angle))
    c_single = 0.8 * c_b * math.cos(g.beta) / q  # C_M = 0.8, C_R = 1
    return c_single, c_single * (0.75 * g.transverse_contact_ratio + 0.25)


#: Standard solid steel spur pairs across 17–100 teeth, x from −0.5 to +0.5 and modules 2–6 mm
#: (a pinion of 22 teeth at x = −0.5 would be undercut, which the geometry refuses).
ISO_PAIRS = [
    (17, 100, 0.5, 0.0, 5e-3),
    (20, 40, 0.0, 0.0, 3e-3),
    (18, 72, 0.0, 0.0, 4e-3),
    (25, 50, 0.3, 0.1, 2e-3),
    (30, 30, 0.0, 0.0, 3e-3),
    (40, 80, 0.0, 0.0, 2e-3),
    (60, 100, -0.5, 0.5, 6e-3),
    (100, 100, 0.0, 0.0, 2e-3),
    (40, 60, 0.5, -0.5, 3e-3),
]


def _stiffness_ratios_to_iso(z1, z2, x1, x2, module, compliance):
    """c' and cγα of the LTCA over ISO 6336-1 method B at 300 N/mm (F_t/b at the reference
    circle), and the geometry."""
    g = GearPairGeometry(z1, z2, module, pinion_shift=x1, gear_shift=x2)
    per = loaded_contact(g, LoadCase(torque_for(g, 300e3)), compliance, solver=SolverOptions(32, 2)).per_roll_angle
    c_single = per.loc[per["pairs_in_contact"] == 1, "k_m"].max() / g.face_width * 1e-9  # N/(mm µm)
    c_mean = per["k_m"].mean() / g.face_width * 1e-9
    iso_single, iso_mean = iso_stiffness(g)
    return c_single / iso_single, c_mean / iso_mean


@pytest.mark.parametrize("z1, z2, x1, x2, module", ISO_PAIRS)
def test_mesh_stiffness_of_the_fe_tooth_is_within_ten_percent_of_iso_6336(z1, z2, x1, x2, module):
    # Reference: ISO 6336-1 method B, c' (single pair) and cγα = c'(0.75 εα + 0.25) per unit
    # face width, above 100 N/mm (here 300 N/mm); ISO's c' includes C_M = 0.8, its fit of
    # measurements to the theoretical c'_th. With the finite-element tooth on its body
    # (compliance "fe") the model is 0.93–1.08 of it on these pairs (docs/tca.md §2).
    pytest.importorskip("skfem")
    single, mean = _stiffness_ratios_to_iso(z1, z2, x1, x2, module, ComplianceOptions(model="fe"))
    assert 0.9 < single < 1.1
    assert 0.9 < mean < 1.1
    assert mean == pytest.approx(single, rel=0.03)


@pytest.mark.parametrize("z1, z2, x1, x2, module", ISO_PAIRS)
def test_analytical_mesh_stiffness_against_iso_6336(z1, z2, x1, x2, module):
    # Reference: ISO 6336-1 method B as above. The analytical tooth (cantilever on the rack-cut
    # section, body as an elastic ring) is 1.01–1.15 times as compliant as the finite-element
    # tooth (docs/tca.md §2), so its stiffness is 0.84–1.01 of ISO's on ISO_PAIRS, the least for
    # many teeth; the test holds 0.82–1.05 and the model's dependence on z and x as ISO's.
    single, mean = _stiffness_ratios_to_iso(z1, z2, x1, x2, module, ComplianceOptions())
    assert 0.82 < single < 1.05
    assert 0.82 < mean < 1.05
    assert mean == pytest.approx(single, rel=0.03)


def test_refining_cells_and_roll_angles_changes_stiffness_and_te_below_one_percent():
    # Reference: convergence of the discretisation: a crowned, misaligned helical pair on 32
    # roll angles × 16 slices against 64 × 32 (the coarse roll angles are every other fine one).
    g = GearPairGeometry(20, 40, 3e-3, helix_angle=15.0, face_width=25e-3)
    case = LoadCase(
        torque_for(g, 300e3),
        modifications=FlankModifications(lead_crowning=8e-6, pinion_tip_relief=10e-6, pinion_tip_relief_length=2e-3),
        misalignment=Misalignment(in_plane=1e-4),
    )
    coarse = loaded_contact(g, case, solver=SolverOptions(32, 16)).per_roll_angle
    fine = loaded_contact(g, case, solver=SolverOptions(64, 32)).per_roll_angle.iloc[::2].reset_index(drop=True)
    assert coarse["k_m"].mean() == pytest.approx(fine["k_m"].mean(), rel=0.01)
    np.testing.assert_allclose(coarse["e_loaded"], fine["e_loaded"], rtol=0.01)
    assert pp(coarse["e_loaded"]) == pytest.approx(pp(fine["e_loaded"]), abs=0.01 * fine["e_loaded"].mean())


def test_tip_relief_te_is_not_monotonic_in_load_and_stiffness_grows():
    # Reference: Harris (1958) / Welbourn: with tip relief the loaded-TE peak-to-peak falls to a
    # minimum near the load the relief is designed for and rises beyond it; the mean mesh
    # stiffness grows with load as the relieved flanks come into contact and Hertz stiffens.
    # The unloaded TE does not depend on load.
    pb, eps = SPUR.base_pitch, SPUR.transverse_contact_ratio
    mods = FlankModifications(
        pinion_tip_relief=15e-6,
        pinion_tip_relief_length=(eps - 1) * pb,
        gear_tip_relief=15e-6,
        gear_tip_relief_length=(eps - 1) * pb,
    )
    runs = [
        loaded_contact(
            SPUR, LoadCase(torque_for(SPUR, w), modifications=mods), solver=SolverOptions(32, 1)
        ).per_roll_angle
        for w in (50e3, 200e3, 800e3)
    ]
    te = [pp(r["e_loaded"]) for r in runs]
    assert te[1] < 0.5 * te[0] and te[1] < 0.5 * te[2]
    k = [r["k_m"].mean() for r in runs]
    assert k[0] < k[1] < k[2]
    for r in runs[1:]:
        np.testing.assert_array_equal(r["e_unloaded"], runs[0]["e_unloaded"])


def test_helical_te_falls_as_the_overlap_ratio_approaches_an_integer():
    # Reference: the total contact-line length of an unmodified helical pair is constant at an
    # integer overlap ratio (Niemann–Winter; Smith, Gear Noise and Vibration), so its loaded
    # TE varies least there.
    m, b = 3e-3, 30e-3
    te = []
    for overlap in (0.5, 0.8, 1.0):
        g = GearPairGeometry(20, 40, m, helix_angle=math.degrees(math.asin(overlap * math.pi * m / b)), face_width=b)
        te.append(
            pp(
                loaded_contact(g, LoadCase(torque_for(g, 300e3)), solver=SolverOptions(32, 24)).per_roll_angle[
                    "e_loaded"
                ]
            )
        )
    assert te[0] > te[1] > te[2]
    assert te[2] < 0.2 * te[0]


def test_coast_flank_is_the_mirror_image(tmp_path):
    # Reference: mirror symmetry of the pair in the plane of the axes. The coast flank of a
    # pair is the drive flank of its mirror image: helix hand reversed, out-of-plane
    # misalignment reversed, in-plane misalignment unchanged.
    g = GearPairGeometry(20, 40, 3e-3, helix_angle=10.0)
    mirror = GearPairGeometry(20, 40, 3e-3, helix_angle=-10.0)
    torque = torque_for(g, 200e3)
    mis = Misalignment(in_plane=1e-4, out_of_plane=2e-4)
    coast = loaded_contact(g, LoadCase(torque, "coast", misalignment=mis), solver=COARSE)
    drive = loaded_contact(mirror, LoadCase(torque, "drive", misalignment=Misalignment(1e-4, -2e-4)), solver=COARSE)
    np.testing.assert_allclose(coast.cells["f"], drive.cells["f"], rtol=1e-9, atol=1e-9 * drive.cells["f"].max())
    np.testing.assert_allclose(coast.per_roll_angle["e_loaded"], drive.per_roll_angle["e_loaded"], rtol=1e-9)
    # ... and differs from the drive flank of the same pair, which sees the tilt the other way.
    same = loaded_contact(g, LoadCase(torque, "drive", misalignment=mis), solver=COARSE)
    assert not np.allclose(same.per_roll_angle["e_loaded"], coast.per_roll_angle["e_loaded"], rtol=1e-3)
    # The coast table is a valid contact table, recorded as such.
    pair = contact_pair(g, 2e-3, 1.6e-2, 20e-6, 0.03)
    cells = read_contact_table(write_csv(coast.to_pandas(), tmp_path / "coast.csv"), pair)
    assert set(pd.read_csv(tmp_path / "coast.csv")["flank"]) == {"coast"}
    c = condense(cells, pair)
    np.testing.assert_allclose(c["lambda_p"], g.base_radii[0] * math.cos(g.base_helix_angle), rtol=1e-12)
    np.testing.assert_allclose(c["lambda_g"], g.base_radii[1] * math.cos(g.base_helix_angle), rtol=1e-12)
    # In the real frame: the coast line of action is the mirror of the drive one in the plane
    # of the axes (x–z), and the recorded normal (the load on the pinion) points back to it.
    d = condense(read_contact_table(write_csv(same.to_pandas(), tmp_path / "drive.csv"), pair), pair)
    np.testing.assert_allclose(c[["loa_x", "loa_y"]].mean(), [-d["loa_x"].mean(), d["loa_y"].mean()], rtol=1e-9)


def test_regeneration_is_bit_identical(tmp_path):
    # Reference: determinism on one machine: the same inputs write the same bytes.
    g = GearPairGeometry(20, 40, 3e-3, helix_angle=12.0)
    case = LoadCase(150.0, modifications=FlankModifications(lead_crowning=5e-6))
    paths = [write_csv(loaded_contact(g, case, solver=COARSE).to_pandas(), tmp_path / f"t{i}.csv") for i in (0, 1)]
    assert paths[0].read_bytes() == paths[1].read_bytes()


def test_independent_slices_without_coupling_give_uniform_spur_loads():
    # Reference: the coupling weights integrate to 1 (a uniform load gives each slice its own
    # deflection), so for an unmodified spur pair coupled and uncoupled slices agree.
    case = LoadCase(torque_for(SPUR, 300e3))
    a = loaded_contact(SPUR, case, solver=COARSE)
    b = loaded_contact(SPUR, case, ComplianceOptions(coupling=False), solver=COARSE)
    np.testing.assert_allclose(a.cells["f"], b.cells["f"], rtol=1e-9)


def test_helical_slices_in_the_normal_section_follow_iso_across_the_helix_angle():
    # Reference: ISO 6336-1 method B for helical pairs (q' at z_n = z/cos³β, c' ∝ cos β,
    # cγα = c'(0.75 εα + 0.25)), against the model's mean mesh stiffness in the transverse
    # section (k_n cos²β_b, the section ISO's cγ refers to) of 20/40 teeth, m_n = 3 mm,
    # b = 30 mm at 300 N/mm. With independent slices the teeth in their normal section follow
    # ISO's β-dependence: the ratio moves by under 3 % from 0° to 30° (measured 1.009–1.015; the
    # transverse sections of earlier versions rose by 50 %). The face coupling adds 12 % at 30°,
    # which the 3-D tooth confirms (docs/tca.md §2, §5): a measured disagreement with ISO.
    ratios = []
    for beta in (0.0, 10.0, 20.0, 30.0):
        g = GearPairGeometry(20, 40, 3e-3, helix_angle=beta, face_width=0.03)
        per = loaded_contact(
            g, LoadCase(torque_for(g, 300e3)), ComplianceOptions(coupling=False), solver=SolverOptions(32, 24)
        ).per_roll_angle
        k_t = per["k_m"].mean() * math.cos(g.base_helix_angle) ** 2 / g.face_width * 1e-9
        ratios.append(k_t / iso_stiffness(g)[1])
    assert max(ratios) / min(ratios) < 1.03
