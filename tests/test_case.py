"""The case object, the status vocabulary and the options: one contract for both mesh models."""

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from gearpipe.case import Case
from gearpipe.config import load_config, read_yaml
from gearpipe.continuation import END_STATUSES, continuation_start
from gearpipe.errors import GearpipeError
from gearpipe.options import ContinuationOptions, FrequencyGrid, SolverOptions
from gearpipe.stability import UNIT_CIRCLE_TOL, shoot
from gearpipe.status import Status, StatusError, enforce

ROOT = Path(__file__).resolve().parents[1]
CONFIG = load_config(ROOT / "config" / "config.yaml")
#: A small grid through the period-one resonance of both models, and a short record.
GRID = FrequencyGrid(0.9, 1.1, 0.05)
SOLVER = SolverOptions(steps_per_period=64, transient_periods=60, record_periods=16, max_period=8, on_divergence="mark")
SWEEP_COLUMNS = [
    "omega",
    "direction",
    "rms",
    "mean",
    "min",
    "max",
    "impact",
    "period",
    "status",
    "floquet_max",
    "floquet_kind",
    "lyapunov",
    "lyapunov_error",
    "attractor",
]
#: One case of each mesh model (pysindy runs one test over all its methods; we over both models).
MODELS = {"harmonic": ("mean_load", "Tp-0.2"), "exact": ("exact_mean_load", "load_case-T125")}


@pytest.fixture(scope="module", params=sorted(MODELS))
def computed(request):
    """A case of each mesh model on the small grid, with its response, tables and branches."""
    study, name = MODELS[request.param]
    full = Case.from_config(CONFIG, study, name, ROOT)
    spec = dataclasses.replace(full.spec, grid=GRID, solver=SOLVER)
    case = dataclasses.replace(full, spec=spec)  # the same mesh and groups, a small job
    response = case.frequency_response()
    sweep_t, poincare_t = response.to_pandas(), response.poincare_to_pandas()
    return request.param, case, response, sweep_t, poincare_t, case.continuation(sweep_t, poincare_t)


def test_sweep_table_contract_holds_for_both_mesh_models(computed):
    model, case, response, table, poincare, _ = computed
    assert list(table.columns[: len(SWEEP_COLUMNS)]) == SWEEP_COLUMNS
    assert table["direction"].tolist() == ["up"] * GRID.size + ["down"] * GRID.size + ["ltv"] * GRID.size
    assert table.loc[table.direction == "down", "omega"].tolist() == GRID.values()[::-1].tolist()
    assert table["period"].dtype == np.int64
    assert set(table["status"]) <= {Status.OK.value, Status.UNBOUNDED.value}
    assert response.check("return", case.label) in (Status.OK, Status.DIVERGED)
    for key, value in case.parameters.items():  # the case's parameters as columns
        assert (table[key] == value).all()
    assert len(poincare) == 3 * GRID.size * SOLVER.record_periods
    physical = {"mesh_frequency_hz", "pinion_speed_rpm"} <= set(table.columns)
    assert physical == (model == "exact")
    if physical:  # Reference: the definitions ω = ω~ ωn and rpm = 60 f_mesh / N_p.
        omega_n = case.scales.groups.omega_n
        np.testing.assert_allclose(table["mesh_frequency_hz"], table["omega"] * omega_n / (2 * np.pi), rtol=1e-15)
        np.testing.assert_allclose(table["pinion_speed_rpm"], table["mesh_frequency_hz"] * 60 / 10, rtol=1e-15)
        assert case.metadata["groups"]["omega_n"] == omega_n


def test_periodic_states_are_fixed_points_of_the_shot_map_for_both_mesh_models(computed):
    # Reference: shooting (Newton on P^n(x) − x) from each swept period-n state converges
    # to that state, with the multiplier the sweep recorded.
    _, case, response, *_ = computed
    up = response.up
    periodic = np.flatnonzero(up.period >= 1)
    assert len(periodic) >= 3
    for i in periodic:
        orbit = shoot(
            case.mesh,
            case.pair,
            up.omega[i],
            up.section[i, 0],
            int(up.period[i]),
            SOLVER,
            discretisation=case.discretisation,
        )
        assert orbit.status is Status.CONVERGED
        np.testing.assert_allclose(orbit.state, up.section[i, 0], atol=1e-5)
        assert up.floquet_max[i] == pytest.approx(orbit.largest_multiplier, rel=1e-6)
        assert up.floquet_max[i] <= 1 + UNIT_CIRCLE_TOL


def test_details_reproduce_the_swept_records_for_both_mesh_models(computed):
    # Reference: the sweep's own record; a detail started from its first Poincaré point with
    # no transient integrates the same steps.
    model, case, response, _, poincare, _ = computed
    details = case.details(poincare, "down", [GRID.values()[2]])
    d = details.details[0]
    i = int(np.flatnonzero(np.isclose(response.down.omega, d.omega))[0])
    assert d.p.std() == pytest.approx(response.down.rms[i], rel=1e-12)
    time_table = details.to_pandas()
    assert ({"dte_um", "mesh_force_n"} <= set(time_table.columns)) == (model == "exact")
    with pytest.raises(GearpipeError, match="no up Poincaré point at omega = 3"):
        case.details(poincare, "up", [3.0])


def test_continuation_starts_at_the_first_period_one_state_for_both_mesh_models(computed):
    # Reference: the sweep table; the branch passes through the swept state it started from.
    _, _, response, sweep_t, poincare, result = computed
    w, state = continuation_start(sweep_t, poincare)
    i = int(np.flatnonzero(response.up.period == 1)[0])
    assert w == response.up.omega[i] and result.start_omega == w
    main = result.branches[0]
    k = int(np.argmin(np.abs(np.array(main.omega) - w)))
    np.testing.assert_allclose(main.state[k], state, atol=1e-6)
    table = result.to_pandas()
    assert set(table["end_status"]) | set(table["start_status"]) <= set(END_STATUSES)
    assert continuation_start(sweep_t[sweep_t["period"] != 1], poincare) is None


def test_status_vocabulary_and_policy():
    assert Status("unbounded") is Status.UNBOUNDED and Status.UNBOUNDED == "unbounded"
    assert Status.from_kernel(0) is Status.OK and Status.from_kernel(1) is Status.DIVERGED
    assert all(s.message for s in Status)
    assert enforce(Status.DIVERGED, "return", "here") is Status.DIVERGED
    assert enforce(Status.CONVERGED, "raise", "here") is Status.CONVERGED
    with pytest.raises(StatusError, match="^case x: Newton did not converge") as err:
        enforce(Status.NOT_CONVERGED, "raise", "case x")
    assert err.value.status is Status.NOT_CONVERGED
    with pytest.raises(GearpipeError, match="policy must be one of raise, return, got 'warn'"):
        enforce(Status.OK, "warn", "here")
    assert SolverOptions().policy == "raise" and SolverOptions(on_divergence="mark").policy == "return"


def test_schema_keys_are_the_option_fields():
    # One source of truth: the config's grid, solver and continuation keys are the fields of
    # the option dataclasses they make (a field the schema lacks cannot be configured; a key
    # the dataclass lacks would fail when the options are made).
    defs = read_yaml(ROOT / "gearpipe" / "schemas" / "config.schema.yaml")["$defs"]
    for key, options in (("grid", FrequencyGrid), ("solver", SolverOptions), ("continuation", ContinuationOptions)):
        assert set(defs[key]["properties"]) == {f.name for f in dataclasses.fields(options)}, key


def test_continuation_options_come_from_the_config(tmp_path):
    import yaml

    cfg = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    cfg["continuation"] = {"ds_max": 0.05, "newton_max_iterations": 5}
    path = tmp_path / "config.yaml"
    path.write_text(yaml.safe_dump(cfg))
    spec = load_config(path).case("mean_load", "Tp-2")
    assert spec.continuation == ContinuationOptions(ds_max=0.05, newton_max_iterations=5)
    assert type(spec).from_json(spec.to_json()) == spec
    cfg["continuation"] = {"ds": 0.5}
    path.write_text(yaml.safe_dump(cfg))
    with pytest.raises(GearpipeError, match="continuation: continuation steps must satisfy ds_min <= ds <= ds_max"):
        load_config(path)
