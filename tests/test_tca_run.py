"""The tca entry point: mappings in, a contact table on disk that the pipeline reads."""

import numpy as np
import pandas as pd
import pytest

from gearpipe.errors import GearpipeError
from gearpipe.tca import GearPairGeometry, contact_pair, tca
from gearpipe.tca.condense import condense
from gearpipe.tca.contact import read_contact_table

GEOMETRY = {"pinion_teeth": 20, "gear_teeth": 40, "normal_module": 3e-3, "helix_angle": 10.0, "face_width": 20e-3}
SOLVER = {"roll_angles": 16, "face_cells": 8}


@pytest.mark.parametrize("suffix", [".csv", ".parquet"])
def test_tca_writes_a_table_condense_reads(tmp_path, suffix):
    # Reference: the format check of read_contact_table and involute kinematics (λp = r_b1 cos β_b).
    path = tmp_path / f"coast{suffix}"
    tca(
        GEOMETRY,
        150.0,
        "coast",
        modifications={"lead_crowning": 5e-6},
        compliance={"material": {"youngs_modulus": 2.1e11}},
        solver=SOLVER,
        out=path,
    )
    geom = GearPairGeometry(**GEOMETRY)
    pair = contact_pair(geom, 2e-3, 1.6e-2, 20e-6, 0.03)
    cells = read_contact_table(path, pair)
    c = condense(cells, pair)
    np.testing.assert_allclose(c["lambda_p"], geom.base_radii[0] * np.cos(geom.base_helix_angle), rtol=1e-12)
    assert set((pd.read_parquet(path) if suffix == ".parquet" else pd.read_csv(path))["flank"]) == {"coast"}


def test_material_scales_the_compliance():
    # Reference: linear elasticity; with unmodified flanks the loaded TE at a given load is
    # all elastic, tooth terms ∝ 1/E, Hertz ∝ 1/E up to ln b_H (b_H ∝ √(1/E)): halving E
    # nearly doubles the TE (between 1.9 and 2.1 ×).
    soft = tca(GEOMETRY, 150.0, compliance={"material": {"youngs_modulus": 103e9}}, solver=SOLVER).per_roll_angle
    hard = tca(GEOMETRY, 150.0, compliance={"material": {"youngs_modulus": 206e9}}, solver=SOLVER).per_roll_angle
    ratio = soft["e_loaded"] / hard["e_loaded"]
    assert ratio.between(1.9, 2.1).all()


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(geometry={**GEOMETRY, "teeth": 3}), r"^geometry\.teeth: unknown parameter"),
        (dict(modifications={"tip_relief": 1e-6}), r"^modifications\.tip_relief: unknown parameter"),
        (dict(compliance={"material": {"E": 1.0}}), r"^compliance\.pinion_material\.E: unknown parameter"),
        (dict(flank="back"), r"^flank: "),
        (dict(pinion_torque=-1.0), r"^pinion_torque: "),
    ],
)
def test_bad_input_is_one_line_naming_the_parameter(kwargs, message):
    args = {**dict(geometry=GEOMETRY, pinion_torque=150.0, solver=SOLVER), **kwargs}
    with pytest.raises(GearpipeError, match=message):
        tca(**args)


def test_tca_of_the_baseline_hypoid_from_the_config(tmp_path):
    # Reference: the config's gear pair (axes) condenses the table; conjugacy gives
    # λgm/λpm = N_g/N_p = 4.3 (Wang, Lim & Li 2007).
    from pathlib import Path

    from gearpipe.config import load_config
    from gearpipe.tca.sample_data import HYPOID_MEAN_POINT, HYPOID_PAIR

    pair = load_config(Path(__file__).resolve().parents[1] / "config" / "config.yaml").gear_pair
    axes = {
        name: {"point": list(getattr(pair, name).point), "direction": list(getattr(pair, name).direction)}
        for name in ("pinion_axis", "gear_axis")
    }
    geometry = {"pinion_teeth": 10, "gear_teeth": 43, **axes, "mean_point": list(HYPOID_MEAN_POINT)}
    path = tmp_path / "T125.csv"
    tca(geometry, 125.0, modifications={"lead_crowning": 40e-6, "profile_crowning": 15e-6}, solver=SOLVER, out=path)
    c = condense(read_contact_table(path, pair), pair)
    np.testing.assert_allclose(c["lambda_g"] / c["lambda_p"], 4.3, rtol=1e-9)
    assert pair.pinion_axis == HYPOID_PAIR.pinion_axis
    with pytest.raises(GearpipeError, match=r"^geometry\.gear_axis: "):
        tca({**geometry, "gear_axis": [0, 1, 0]}, 125.0, solver=SOLVER)
