"""Contact-pattern data and figure of the LTCA."""

import numpy as np
import pytest

from gearpipe.tca import (
    FlankModifications,
    GearPairGeometry,
    LoadCase,
    SolverOptions,
    loaded_contact,
)
from gearpipe.tca.figures import contact_pattern, contact_pattern_figure, save_figure

SPUR = GearPairGeometry(20, 40, 3e-3)
SOLVER = SolverOptions(roll_angles=16, face_cells=8)


def test_pattern_of_an_unmodified_spur_pair():
    # Reference: torque balance by hand: uniform across the face, and in the single-pair zone
    # the line load is F/b = T/(r_b1 b), the largest of the cycle.
    torque = 150.0
    p = contact_pattern(loaded_contact(SPUR, LoadCase(torque), solver=SOLVER))
    spread = p.groupby(["roll_angle", "pair"])["line_load"].agg(lambda q: q.max() - q.min())
    assert (spread <= 1e-9 * p["line_load"].max()).all()
    assert p["line_load"].max() == pytest.approx(torque / (SPUR.base_radii[0] * SPUR.face_width), rel=1e-12)


def test_crowned_pattern_is_centred_and_spreads_with_load(tmp_path):
    # Reference: symmetric lead crowning puts the largest line load at mid-face, and more load
    # loads more of the face (the contact ellipse grows).
    mods = FlankModifications(lead_crowning=20e-6)
    results = {
        f"{t:g} N m": loaded_contact(SPUR, LoadCase(t, modifications=mods), solver=SOLVER) for t in (50.0, 400.0)
    }
    light, heavy = (contact_pattern(r) for r in results.values())
    b = SPUR.face_width
    assert abs(light.loc[light["line_load"].idxmax(), "y"] - b / 2) <= b / 8
    assert np.ptp(heavy["y"]) > np.ptp(light["y"])
    path = save_figure(contact_pattern_figure(results, "crowned spur pair"), tmp_path / "pattern.png")
    assert path.stat().st_size > 10_000
