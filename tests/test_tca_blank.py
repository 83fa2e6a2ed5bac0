"""Bevel and hypoid blanks by ISO 23509 (gearpipe.tca.blank).

References: the standard's own worked samples (Annex F, samples 1 and 2, tests/data), and
geometric identities the formulas must satisfy without stating them: pitch cones tangent at the
mean point, their generatrices at the pitch-plane offset angle, one normal module on both
members, and for bevel pairs the apexes at the crossing point."""

import math

import numpy as np
import pytest
from iso23509_annex_f import SAMPLE_1, SAMPLE_2  # tests/data, on the path by conftest

from gearpipe.errors import GearpipeError
from gearpipe.tca.blank import BlankDesign, blank, limit_pressure_angle_and_radius

#: The standard prints three decimals but computes with rounded intermediates (its m_mn to three
#: decimals: sample 1's ham1 is 3.213 × 1.50526 = 4.836, not 4.837) and stops method 1's
#: iteration at |ρ_mβ/ρ_lim − 1| ≤ 0.01, where gearpipe takes the root: four units of the last
#: printed digit, or 5e-5 of the value (the mean normal diameters, 119 and 585 mm in sample 2,
#: go with 1/cos² of the rounded angles).
TOL_ABS, TOL_REL = 0.004, 5e-5
#: Sample 2's printed mean chordal addendum of the pinion, 3.432, equals its mean addendum
#: h_am1: formula (215) adds 0.5·d_mn1·cos δ1·(1 − cos(s_mn1/d_mn1)) = 0.047 mm, as sample 1's
#: printed values do (4.955 = 4.836 + 0.119). A misprint of the sample, left out.
MISPRINTS = {("2", "hamc1")}


def _design(sample, **change):
    return BlankDesign.from_depth_factors(**{**sample["design"], **change})


@pytest.mark.parametrize("name,sample", [("1", SAMPLE_1), ("2", SAMPLE_2)])
def test_every_printed_value_of_the_standard_samples(name, sample):
    b = blank(_design(sample))
    off = {}
    for symbol, printed in sample["printed"].items():
        if (name, symbol) in MISPRINTS:
            continue
        if abs(b[symbol] - printed) > max(TOL_ABS, TOL_REL * abs(printed)):
            off[symbol] = (printed, round(b[symbol], 5))
    assert not off, f"sample {name}: (printed, gearpipe) {off}"
    # Two thirds agree to the printed rounding itself (78 of 108 in sample 1, 68 of 98 in 2).
    within = sum(abs(b[s] - v) <= 5e-4 + 1e-12 for s, v in sample["printed"].items())
    assert within >= 2 / 3 * len(sample["printed"])


def test_method_1_reaches_the_cutter_radius_and_the_desired_spiral_angle():
    """At the root, the limit radius of lengthwise curvature is the cutter radius (the
    method's condition) and the pinion spiral angle is the desired one within the method's
    own approximation (the standard prints 49.998° for 50°)."""
    d = _design(SAMPLE_2)
    b = blank(d)
    r = [math.radians(b[k]) for k in ("delta1", "delta2", "beta_m1", "beta_m2", "zeta_mp")]
    _, rho_lim = limit_pressure_angle_and_radius(b["Rm1"], b["Rm2"], *r)
    assert rho_lim == pytest.approx(d.cutter_radius, rel=1e-9)
    assert abs(b["beta_m1"] - d.spiral_angle) < 0.01


def _mean_point_cones(b, offset):
    """The two pitch cones rebuilt in 3-D from the table alone (shaft angle 90°): the wheel
    axis z through the crossing point, the pinion axis x at height ``offset`` on y; the mean
    point at tzm1 along x and tzm2 along z, at the two mean pitch radii, the apexes Rm cos δ
    away along each axis. Returns (generatrix, normal) of each cone at the mean point."""
    r1, r2, x, z = b["dm1"] / 2, b["dm2"] / 2, b["tzm1"], b["tzm2"]
    y = math.sqrt(r2**2 - x**2)
    P = np.array([x, y, z])
    assert math.hypot(y - offset, z) == pytest.approx(r1, rel=1e-9)  # on the pinion's mean circle
    d1, d2 = math.radians(b["delta1"]), math.radians(b["delta2"])
    apex2 = np.array([0.0, 0.0, z - b["Rm2"] * math.cos(d2)])
    apex1 = np.array([x - b["Rm1"] * math.cos(d1), offset, 0.0])
    out = []
    for apex, foot, delta in ((apex1, np.array([x, offset, 0.0]), d1), (apex2, np.array([0.0, 0.0, z]), d2)):
        g = (apex - P) / np.linalg.norm(apex - P)
        axis = (foot - apex) / np.linalg.norm(foot - apex)
        assert math.acos(axis @ -g) == pytest.approx(delta, abs=1e-11)  # the cone's half angle
        radial = P - foot
        n = radial - (radial @ g) * g
        out.append((g, n / np.linalg.norm(n)))
    return out


@pytest.mark.parametrize("offset", [10.0, 15.0, 25.0, 40.0])
def test_hypoid_pitch_cones_touch_at_the_mean_point(offset):
    """The standard's closed forms describe two cones tangent at the mean point whose
    generatrices there make the offset angle ζmp, with one normal module on both members."""
    b = blank(_design(SAMPLE_2, offset=offset))
    (g1, n1), (g2, n2) = _mean_point_cones(b, offset)
    assert np.linalg.norm(np.cross(n1, n2)) < 1e-9
    assert math.degrees(math.acos(g1 @ g2)) == pytest.approx(b["zeta_mp"], abs=1e-7)
    assert b["beta_m1"] - b["beta_m2"] == pytest.approx(b["zeta_mp"], abs=1e-9)
    m1 = b["dm1"] * math.cos(math.radians(b["beta_m1"])) / 13
    m2 = b["dm2"] * math.cos(math.radians(b["beta_m2"])) / 42
    assert m1 == pytest.approx(m2, rel=1e-12) and m2 == pytest.approx(b["m_mn"], rel=1e-12)


@pytest.mark.parametrize("shaft_angle", [60.0, 90.0, 115.0])
def test_bevel_cones_share_their_apex_at_the_crossing_point(shaft_angle):
    """Without offset: the pitch angles add up to the shaft angle, tan δ1 = sin Σ/(u + cos Σ)
    (rolling cones), the mean radii are in the tooth ratio and both apexes lie at the crossing
    point (tz = 0, from the axial distances of formulas (129)–(131))."""
    b = blank(_design(SAMPLE_1, shaft_angle=shaft_angle, gear_addendum_angle=1.0, gear_dedendum_angle=3.0))
    s = math.radians(shaft_angle)
    assert b["delta1"] + b["delta2"] == pytest.approx(shaft_angle, abs=1e-12)
    assert math.tan(math.radians(b["delta1"])) == pytest.approx(math.sin(s) / (39 / 14 + math.cos(s)), rel=1e-12)
    assert b["dm1"] / b["dm2"] == pytest.approx(14 / 39, rel=1e-12)
    assert abs(b["tz1"]) < 1e-9 and abs(b["tz2"]) < 1e-9
    assert b["beta_m1"] == b["beta_m2"] == 35.0


def test_the_blank_table():
    df = blank(_design(SAMPLE_2)).to_pandas()
    assert list(df.columns) == ["symbol", "quantity", "value", "unit", "formula"]
    assert df["symbol"].is_unique and df["value"].notna().all()
    assert df.set_index("symbol").loc["delta2", "unit"] == "deg"


@pytest.mark.parametrize(
    "change,key",
    [
        (dict(offset=0.0), "offset"),
        (dict(method=0), "offset"),
        (dict(method=2), "method"),
        (dict(cutter_radius=5.0), "cutter_radius"),
        (dict(cutter_radius=-1.0), "cutter_radius"),
        (dict(pinion_teeth=50), "gear_teeth"),
        (dict(face_width=200.0), "face_width"),
        (dict(offset=200.0), "offset"),
        (dict(backlash_kind="sideways"), "backlash_kind"),
        (dict(drive_pressure_angle=50.0), "drive_pressure_angle"),
        (dict(spiral_angle=float("nan")), "spiral_angle"),
        (dict(method=0, offset=0.0, face_width=95.0), "face_width"),  # past the apex (R_e2 = 93.97 mm)
    ],
)
def test_a_design_the_method_refuses_is_a_one_line_error_naming_the_key(change, key):
    sample = SAMPLE_1 if change.get("method") == 0 and "face_width" in change else SAMPLE_2
    with pytest.raises(GearpipeError) as info:
        blank(_design(sample, **change))
    message = str(info.value)
    assert message.startswith(f"{key}:") and "\n" not in message


@pytest.mark.parametrize(
    "data,key",
    [
        ({**SAMPLE_2["design"], "cutter_radus": 60.0}, "cutter_radus"),
        ({k: v for k, v in SAMPLE_2["design"].items() if k != "gear_teeth"}, "gear_teeth"),
        ({k: v for k, v in SAMPLE_2["design"].items() if k != "depth_factor"}, "depth_factor"),
        ({**SAMPLE_2["design"], "profile_shift": 0.2}, "profile_shift"),  # type I beside type II
    ],
)
def test_a_design_file_with_a_wrong_key_names_it(data, key):
    with pytest.raises(GearpipeError, match=rf"^{key}: "):
        BlankDesign.from_dict(data)


def test_all_four_backlash_definitions_thin_the_teeth_alike():
    """The four allowances of 7.8 differ by the angles between their directions only: for a
    backlash j each takes the same order of thickness off (outer ones scaled by Rm/Re)."""
    cuts = {}
    for kind in ("outer_normal", "outer_transverse", "mean_normal", "mean_transverse"):
        b = blank(_design(SAMPLE_2, backlash_kind=kind, backlash=0.2))
        cuts[kind] = blank(_design(SAMPLE_2, backlash_kind="none"))["smn1"] - b["smn1"]
    assert all(c > 0 for c in cuts.values())
    b = blank(_design(SAMPLE_2))
    cos_a = math.cos(math.radians(b["alpha_n"]))
    assert cuts["mean_normal"] == pytest.approx(0.2 / (2 * cos_a), rel=1e-12)  # half the backlash per member
    assert cuts["outer_normal"] / cuts["mean_normal"] == pytest.approx(
        b["Rm2"] * math.cos(math.radians(b["beta_m2"])) / (b["Re2"] * math.cos(math.radians(b["beta_e2"]))), rel=1e-12
    )


def test_the_shipped_design_file_is_the_standard_sample():
    """data/blank/iso23509_sample2.yaml, the README's example, is sample 2 as tested above."""
    from pathlib import Path

    from gearpipe.config import read_yaml

    shipped = read_yaml(Path(__file__).parents[1] / "data" / "blank" / "iso23509_sample2.yaml")
    assert BlankDesign.from_dict(shipped) == _design(SAMPLE_2)


def test_the_blank_subcommand_prints_and_writes_the_table(tmp_path, capsys):
    """``gearpipe blank`` on sample 2 written as a design file (data type II keys): the printed
    table and the Parquet one hold the library's values; a misspelt key is a one-line error."""
    import yaml

    from gearpipe.cli import main
    from gearpipe.tables import read_table

    design = tmp_path / "sample2.yaml"
    design.write_text(yaml.safe_dump(SAMPLE_2["design"]))
    out = tmp_path / "blank.parquet"
    assert main(["blank", str(design), "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "zeta_mp" in printed and "limit pressure angle" in printed
    table = read_table(out, "blank")
    assert table.set_index("symbol").loc["delta2", "value"] == blank(_design(SAMPLE_2))["delta2"]
    # The design the table records is data type I: given back as a file, the same blank.
    again = tmp_path / "again.yaml"
    again.write_text(yaml.safe_dump(table.attrs["gearpipe"]["parameters"]["design"]))
    assert main(["blank", str(again), "--out", str(tmp_path / "again.parquet")]) == 0
    assert read_table(tmp_path / "again.parquet", "blank")["value"].equals(table["value"])
    design.write_text(yaml.safe_dump({**SAMPLE_2["design"], "cutter_radus": 60.0}))
    assert main(["blank", str(design)]) != 0
    error = capsys.readouterr().err.strip()
    assert error.startswith("gearpipe: cutter_radus: not a key") and "\n" not in error
