"""Bad input: a one-line error naming the key, exit status 2, and nothing written."""

import collections
import copy
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow.parquet as pq
import pytest
import yaml

from gearpipe import __version__
from gearpipe.config import load_config
from gearpipe.errors import GearpipeError
from gearpipe.tables import read_metadata

ROOT = Path(__file__).resolve().parents[1]
DEFAULT = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())


def gearpipe(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "gearpipe", *map(str, args)], capture_output=True, text=True, cwd=cwd)


def small_config():
    c = copy.deepcopy(DEFAULT)
    c["grid"] = {"start": 0.5, "stop": 0.6, "step": 0.05}
    c["solver"] = {"steps_per_period": 32, "transient_periods": 10, "record_periods": 8, "max_period": 4}
    c["studies"] = {"mean_load": {"vary": {"Tp": [0.2, 2.0]}}}
    c["details"] = {"d": {"study": "mean_load", "case": {"Tp": 0.2}, "omega": [0.55]}}
    return c


def set_in(config, path, value):
    *parents, last = path
    node = config
    for key in parents:
        node = node[key]
    if value is DELETE:
        del node[last]
    else:
        node[last] = value
    return config


DELETE = object()
BAD = [
    (("baseline", "xii"), 0.03, "baseline: unknown key 'xii'"),
    (("solver", "stepz"), 3, "solver: unknown key 'stepz'"),
    (("colour",), "red", "unknown key 'colour'"),
    (("studies", "mean_load", "varyy"), {"Tp": [1.0]}, "studies.mean_load: unknown key 'varyy'"),
    (("baseline", "xi"), -0.1, "xi must be ≥ 0"),
    (("baseline", "eta"), 0.0, "eta must be > 0"),
    (("baseline", "Tp"), math.nan, "baseline.Tp: must be a finite number"),
    (("baseline", "ka_1"), math.inf, "baseline.ka_1: must be a finite number"),
    (("baseline", "ka_1"), 1.2, "k~ would reach 0"),
    (("baseline", "xi"), "0.03", "baseline.xi: '0.03' is not of type 'number'"),
    (("baseline", "eta"), DELETE, "'eta' is a required property"),
    (("grid", "start"), 0.0, "grid: grid start must be > 0"),
    (("grid", "start"), -1.0, "grid: grid start must be > 0"),
    (("grid", "stop"), 0.1, "grid: grid is empty"),
    (("grid", "step"), 0.0, "grid step must be > 0"),
    (("solver", "steps_per_period"), 8, "steps_per_period must be ≥ 16"),
    (("solver", "steps_per_period"), 32.5, "32.5 is not of type 'integer'"),
    (("solver", "record_periods"), 4, "must be ≥ 2·max_period"),
    (("studies", "mean_load", "vary", "Tp"), [], "should be non-empty"),
    (("studies", "mean_load", "vary", "Tp"), [1.0, 1.0], "lists a value twice"),
    (("details", "d", "omega"), [0.57], "0.57 is not on the study's frequency grid"),
    (("details", "d", "study"), "nope", "details.d.study: no study 'nope'"),
    (("details", "d", "case"), {"Tp": 9.0}, "matches 0 cases"),
    (("run_studies",), ["nope"], "run_studies: no study 'nope' (studies: mean_load)"),
    (("run_studies",), [], "run_studies: [] should be non-empty"),
]


@pytest.mark.parametrize("path, value, message", BAD, ids=[".".join(b[0]) + f"={b[1]!r}" for b in BAD])
def test_bad_config_is_one_line_error(tmp_path, path, value, message):
    cfg = tmp_path / "bad.yaml"
    cfg.write_text(yaml.safe_dump(set_in(small_config(), path, value)))
    r = gearpipe("cases", "--config", cfg)
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"gearpipe: {cfg}: "), r.stderr
    assert message in lines[0]


def test_default_config_has_the_six_harmonic_the_flank_and_four_exact_studies():
    wf = load_config(ROOT / "config" / "config.yaml")
    sizes = {name: len(s.cases) for name, s in wf.studies.items()}
    assert sizes == {
        "mean_load": 6,
        "mesh_damping": 10,
        "stiffness_variation": 8,
        "rotation_radius_variation": 8,
        "kinematic_te_variation": 8,
        "system_parameter": 10,
        "flank_asymmetry": 4,
        "exact_mesh_vs_harmonic": 4,
        "exact_mean_load": 4,
        "exact_mesh_damping": 4,
        "exact_flank_asymmetry": 4,
    }
    rr = wf.studies["rotation_radius_variation"].cases
    assert all(c.parameters["lga_1"] == c.parameters["lpa_1"] for c in rr)


def test_cli_sweep_writes_contract_tables_with_metadata(tmp_path):
    cfg = tmp_path / "c.yaml"
    cfg.write_text(yaml.safe_dump(small_config()))
    out, poincare = tmp_path / "s.parquet", tmp_path / "p.parquet"
    r = gearpipe(
        "sweep", "--config", cfg, "--study", "mean_load", "--case", "Tp-0.2", "--out", out, "--poincare", poincare
    )
    assert r.returncode == 0, r.stderr
    df = pd.read_parquet(out)
    assert {"omega", "direction", "rms", "mean", "min", "max", "impact", "period", "Tp", "xi", "eta", "ka_1"} <= set(df)
    meta = read_metadata(out)
    assert meta["gearpipe_version"] == __version__
    assert meta["units"]["rms"] == "b" and meta["units"]["phik_1"] == "rad"
    assert meta["parameters"]["parameters"]["Tp"] == 0.2 and meta["parameters"]["case"] == "Tp-0.2"
    assert len(pq.read_table(poincare)) == 3 * 3 * 8  # directions × frequencies × recorded periods
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c.yaml", "p.parquet", "s.parquet"]  # no temporaries


def test_columns_are_written_as_the_dataframe_of_them_is(tmp_path):
    # Reference: the DataFrame of the same columns written through pandas (pyarrow's own
    # conversion): a table written from its columns reads back equal, with the same Arrow types.
    from gearpipe.tables import write_table

    columns = {
        "omega": np.array([0.5, 1.0, 1.5]),
        "rms": np.array([0.1, np.nan, 0.2]),  # NaN where a response diverged
        "direction": np.array(["up", "up", "down"], dtype=object),
        "label": np.array(["ω~ = 0.5", "", "T̃p"]),  # numpy unicode, non-ASCII and empty strings
        "period": np.array([1, 0, 32], dtype=np.int64),
        "flag": np.array([True, False, True]),
        "reversed": np.arange(6.0)[::-2],  # not contiguous
    }
    a = write_table(columns, tmp_path / "columns.parquet", "sweep")
    b = write_table(pd.DataFrame(columns), tmp_path / "frame.parquet", "sweep")
    pd.testing.assert_frame_equal(pd.read_parquet(a), pd.read_parquet(b), check_exact=True)
    assert pq.read_schema(a).types == pq.read_schema(b).types
    assert read_metadata(a) == read_metadata(b)
    # No rows (an order table without states): the same columns, strings still strings.
    empty = pd.read_parquet(write_table({k: v[:0] for k, v in columns.items()}, tmp_path / "empty.parquet", "sweep"))
    assert list(empty) == list(columns) and len(empty) == 0
    assert (
        pq.read_schema(tmp_path / "empty.parquet").field("direction").type == pq.read_schema(b).field("direction").type
    )
    with pytest.raises(GearpipeError, match="column x: values of dtype object"):
        write_table({"x": np.array([None, 1.0], dtype=object)}, tmp_path / "bad.parquet", "sweep")
    with pytest.raises(GearpipeError, match="column omega, row 1: inf"):
        write_table({"omega": np.array([1.0, np.inf])}, tmp_path / "inf.parquet", "sweep")
    assert not (tmp_path / "bad.parquet").exists() and not (tmp_path / "inf.parquet").exists()


def test_a_harmonic_sweep_job_does_not_load_pandas(tmp_path):
    # Reference: sys.modules after the command, run as the workflow runs it (--spec). The
    # workflow runs ~50 such jobs; pandas would add about 0.2 s of start-up to each (pyarrow
    # imports it to check its input).
    cfg = tmp_path / "c.yaml"
    cfg.write_text(yaml.safe_dump(small_config()))
    spec = load_config(cfg).case("mean_load", "Tp-0.2").to_json()
    argv = ["sweep", "--spec", spec, "--out", str(tmp_path / "s.parquet"), "--poincare", str(tmp_path / "p.parquet")]
    argv += ["--orders", str(tmp_path / "o.parquet")]
    code = (
        f"import sys; from gearpipe.cli import main; sys.argv = ['gearpipe', *{argv!r}]; main(); "
        "print(sorted(m for m in sys.modules if m.split('.')[0] == 'pandas'))"
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == "[]"
    assert len(pd.read_parquet(tmp_path / "o.parquet")) > 0


def shared_case_config():
    """small_config with a second study whose xi = 0.03 case is mean_load's Tp = 0.2 (the
    baseline's xi) and whose xi = 0.12 case is not."""
    c = small_config()
    c["studies"]["mesh_damping"] = {"vary": {"Tp": [0.2], "xi": [0.03, 0.12]}}
    return c


def test_a_case_of_two_studies_is_swept_once_preferring_a_study_with_continuation(tmp_path):
    # Reference: the sweep keys (model, parameters, grid, solver) of the cases, compared by hand.
    wf = load_config(write_config(tmp_path, shared_case_config()))
    source = wf.sweep_source("mesh_damping", "Tp-0.2_xi-0.03")
    assert (source.study, source.name) == ("mean_load", "Tp-0.2")
    assert source.sweep_key == wf.case("mesh_damping", "Tp-0.2_xi-0.03").sweep_key
    assert wf.sweep_source("mesh_damping", "Tp-0.2_xi-0.12") is None
    assert all(wf.sweep_source("mean_load", c.name) is None for c in wf.studies["mean_load"].cases)
    # A study with continuation sweeps its cases itself, and is where the others take them from,
    # wherever it comes in the config.
    c = shared_case_config()
    c["studies"] = {
        "mesh_damping": c["studies"]["mesh_damping"],
        "mean_load": {**c["studies"]["mean_load"], "continuation": True},
    }
    wf = load_config(write_config(tmp_path, c))
    assert wf.sweep_source("mean_load", "Tp-0.2") is None
    assert wf.sweep_source("mesh_damping", "Tp-0.2_xi-0.03").study == "mean_load"


def write_config(folder, config):
    path = folder / "c.yaml"
    path.write_text(yaml.safe_dump(config))
    return path


def test_copy_sweep_writes_what_sweeping_the_case_writes(tmp_path):
    # Reference: `gearpipe sweep` of the case itself. Its copy of another study's tables of the
    # same case has the same rows and the same case metadata; the copy records what it copied.
    cfg = write_config(tmp_path, shared_case_config())

    def tables(prefix):
        return [tmp_path / f"{prefix}_{kind}.parquet" for kind in ("sweep", "poincare", "orders")]

    for prefix, study, case in (
        ("src", "mean_load", "Tp-0.2"),
        ("own", "mesh_damping", "Tp-0.2_xi-0.03"),
        ("other", "mesh_damping", "Tp-0.2_xi-0.12"),
    ):
        s, p, o = tables(prefix)
        r = gearpipe(
            "sweep", "--config", cfg, "--study", study, "--case", case, "--out", s, "--poincare", p, "--orders", o
        )
        assert r.returncode == 0, r.stderr

    def copy_sweep(source, case="Tp-0.2_xi-0.03"):
        s, p, o = source
        out = tables("copy")
        return gearpipe(
            "copy-sweep",
            "--config",
            cfg,
            "--study",
            "mesh_damping",
            "--case",
            case,
            "--from-sweep",
            s,
            "--from-poincare",
            p,
            "--from-orders",
            o,
            "--out",
            out[0],
            "--poincare",
            out[1],
            "--orders",
            out[2],
        )

    r = copy_sweep(tables("src"))
    assert r.returncode == 0, r.stderr
    for copied, own, source in zip(tables("copy"), tables("own"), tables("src")):
        pd.testing.assert_frame_equal(pd.read_parquet(copied), pd.read_parquet(own), check_exact=True)
        assert read_metadata(copied)["parameters"] == read_metadata(own)["parameters"]
        assert list(read_metadata(copied)["inputs"]) == [str(source)]
    # Tables of a case that differs (in xi), or of two cases mixed: one line, nothing written.
    for f in tables("copy"):
        f.unlink()
    r = copy_sweep(tables("other"))
    assert (
        r.returncode == 2
        and "other_sweep.parquet: the sweep table of mesh_damping/Tp-0.2_xi-0.12, not of a case the same as "
        "mesh_damping/Tp-0.2_xi-0.03"
        in r.stderr
    )
    mixed = tables("src")[:1] + tables("other")[1:]
    r = copy_sweep(mixed)
    assert r.returncode == 2 and "other_poincare.parquet: the poincare table of another case" in r.stderr
    assert not any(f.exists() for f in tables("copy"))


def test_cli_sweep_with_continuation_equals_the_continuation_command(tmp_path, monkeypatch):
    # Reference: `gearpipe continuation` on the tables the sweep wrote, as a separate process.
    from gearpipe.case import Case
    from gearpipe.cli import main
    from gearpipe.errors import GearpipeError

    c = small_config()
    c["grid"] = {"start": 0.8, "stop": 1.2, "step": 0.05}
    del c["details"]
    cfg = tmp_path / "c.yaml"
    cfg.write_text(yaml.safe_dump(c))
    case = ["--config", cfg, "--study", "mean_load", "--case", "Tp-2"]
    t = {k: tmp_path / f"{k}.parquet" for k in ("s", "p", "o", "both", "alone")}
    r = gearpipe("sweep", *case, "--out", t["s"], "--poincare", t["p"], "--orders", t["o"], "--continuation", t["both"])
    assert r.returncode == 0, r.stderr
    r = gearpipe("continuation", *case, "--sweep", t["s"], "--poincare", t["p"], "--out", t["alone"])
    assert r.returncode == 0, r.stderr
    both, alone = pd.read_parquet(t["both"]), pd.read_parquet(t["alone"])
    assert len(both) > 10 and both["stable"].any()
    pd.testing.assert_frame_equal(both, alone)
    assert read_metadata(t["both"])["inputs"] == read_metadata(t["alone"])["inputs"]  # the sweep's tables
    # A continuation that fails leaves none of the job's tables behind.
    for f in t.values():
        f.unlink(missing_ok=True)

    def fails(self, sweep, poincare):
        raise GearpipeError("no branch")

    monkeypatch.setattr(Case, "continuation", fails)
    argv = ["sweep", *map(str, case), "--out", str(t["s"]), "--poincare", str(t["p"]), "--continuation", str(t["both"])]
    assert main(argv) == 2
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c.yaml"]


def test_cli_divergence_is_one_line_and_writes_nothing(tmp_path):
    c = small_config()
    c["baseline"]["ka_1"] = 0.5
    c["grid"] = {"start": 1.9, "stop": 2.0, "step": 0.1}
    del c["details"]
    cfg = tmp_path / "c.yaml"
    cfg.write_text(yaml.safe_dump(c))
    r = gearpipe(
        "sweep",
        "--config",
        cfg,
        "--study",
        "mean_load",
        "--case",
        "Tp-2",
        "--out",
        tmp_path / "s.parquet",
        "--poincare",
        tmp_path / "p.parquet",
    )
    assert r.returncode == 2
    assert (
        r.stderr.strip()
        .splitlines()[-1]
        .startswith("gearpipe: case mean_load/Tp-2: the up sweep diverged at omega = 1.9 (")
    )
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c.yaml"]


def test_cli_unknown_case_and_missing_table(tmp_path):
    cfg = tmp_path / "c.yaml"
    cfg.write_text(yaml.safe_dump(small_config()))
    r = gearpipe(
        "sweep",
        "--config",
        cfg,
        "--study",
        "mean_load",
        "--case",
        "Tp-7",
        "--out",
        "x.parquet",
        "--poincare",
        "y.parquet",
    )
    assert r.returncode == 2 and "has no case 'Tp-7'" in r.stderr
    r = gearpipe("map", tmp_path / "missing.parquet", "--out", tmp_path / "m.parquet")
    assert r.returncode == 2 and "missing.parquet: no such table" in r.stderr
    assert not (tmp_path / "m.parquet").exists()


def test_every_subcommand_has_help():
    for sub in ("cases", "sweep", "map", "detail", "figure", "inspect"):
        r = gearpipe(sub, "--help")
        assert r.returncode == 0 and "usage: gearpipe" in r.stdout


EXACT_BAD = [
    ({"vary": {"load_case": ["T999"]}}, "vary.load_case: no load case 'T999' under exact.load_cases"),
    ({"vary": {"load_case": ["T125"], "mesh": ["spline"]}}, "vary.mesh: mesh must be exact or harmonic_N"),
    (
        {"vary": {"load_case": ["T125"], "ka_1": [0.1]}},
        "vary.ka_1: exact-model studies vary only load_case, mesh, damping_ratio",
    ),
    ({"vary": {"mesh": ["exact"]}}, "vary: an exact-model study must vary load_case"),
    (
        {"vary": {"load_case": ["T125"], "xi": [0.03]}},
        "vary.xi: exact-model studies vary only load_case, mesh, damping_ratio "
        "(damping: vary damping_ratio ζ; ξ = ζ/(1+η) follows)",
    ),
    ({"vary": {"load_case": ["T125"], "damping_ratio": [-0.1]}}, "vary.damping_ratio: damping_ratio must be ≥ 0"),
    (
        {"vary": {"load_case": ["T125"]}, "tie": {"lga_1": "lpa_1"}},
        "tie: exact-model studies take their mesh parameters",
    ),
    ({"model": "harmonic", "vary": {"damping_ratio": [0.03]}}, "vary.damping_ratio: only exact-model studies"),
]


@pytest.mark.parametrize("study, message", EXACT_BAD, ids=[m for _, m in EXACT_BAD])
def test_bad_exact_study_is_one_line_error(tmp_path, study, message):
    c = small_config()
    c["studies"]["ex"] = {"model": "exact", **study}
    cfg = tmp_path / "bad.yaml"
    cfg.write_text(yaml.safe_dump(c))
    r = gearpipe("cases", "--config", cfg)
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1
    assert f"studies.ex.{message}" in r.stderr, r.stderr


def test_exact_studies_share_one_damping_convention():
    # Reference: Eq. (6d) with m_em of Eq. (6c) gives ξ = ζ/(1+η) for c_m = 2ζ sqrt(k_mm m_em),
    # so the damping study's ζ = 0.03 case is the mean-load study's T125 case exactly.
    from gearpipe.tca.condense import condense, mesh_groups
    from gearpipe.tca.contact import read_contact_table

    wf = load_config(ROOT / "config" / "config.yaml")
    cells = read_contact_table(ROOT / "data" / "hypoid" / "T125_drive.csv", wf.gear_pair)
    groups = mesh_groups(condense(cells, wf.gear_pair), wf.gear_pair, 125.0).to_dict()
    assert groups["xi"] == pytest.approx(groups["damping_ratio"] / (1 + groups["eta"]), rel=1e-14)
    mean_load = wf.case("exact_mean_load", "load_case-T125").pair(groups)
    damping = {c.parameters["damping_ratio"]: c.pair(groups) for c in wf.studies["exact_mesh_damping"].cases}
    assert damping[0.03] == mean_load and mean_load.xi == pytest.approx(groups["xi"], rel=1e-14)
    assert damping[0.12].xi == pytest.approx(0.12 / (1 + groups["eta"]), rel=1e-15)


@pytest.fixture(scope="module")
def small_tables(tmp_path_factory):
    """Sweep and Poincaré tables of one case written via --config and via --spec, and a map."""
    d = tmp_path_factory.mktemp("tables")
    cfg = d / "c.yaml"
    cfg.write_text(yaml.safe_dump(small_config()))
    (spec,) = [
        line.split("\t")[2]
        for line in gearpipe("cases", "--config", cfg, "--json").stdout.splitlines()
        if line.split("\t")[1] == "Tp-0.2"
    ]
    for route, args in (
        ("config", ["--config", cfg, "--study", "mean_load", "--case", "Tp-0.2"]),
        ("spec", ["--spec", spec]),
    ):
        r = gearpipe(
            "sweep", *args, "--out", d / f"{route}_sweep.parquet", "--poincare", d / f"{route}_poincare.parquet"
        )
        assert r.returncode == 0, r.stderr
    assert gearpipe("map", d / "config_sweep.parquet", "--out", d / "map.parquet").returncode == 0
    pd.DataFrame({"omega": [0.5]}).to_parquet(d / "foreign.parquet")
    return d


def test_same_case_via_config_and_via_spec_gives_identical_bytes(small_tables):
    # Reference: the two routes name the same case; its tables must not depend on the route.
    for table in ("sweep", "poincare"):
        assert (small_tables / f"config_{table}.parquet").read_bytes() == (
            small_tables / f"spec_{table}.parquet"
        ).read_bytes()
    columns = list(pd.read_parquet(small_tables / "spec_sweep.parquet").columns)
    assert columns[columns.index("Tp") :][:4] == ["Tp", "xi", "eta", "lpa_1"]


WRONG_TABLES = [
    ("frequency-response", ["config_sweep.parquet"], [], "config_sweep.parquet: a sweep table; expected a map table"),
    ("impact-map", ["foreign.parquet"], [], "foreign.parquet: not a gearpipe table; expected a map table"),
    (
        "detail",
        ["map.parquet", "map.parquet"],
        ["--omega", "0.5"],
        "map.parquet: a map table; expected a detail-time table",
    ),
    (
        "stability",
        ["config_poincare.parquet", "config_sweep.parquet", "map.parquet"],
        [],
        "config_poincare.parquet: a poincare table; expected a sweep table",
    ),
    ("mesh-parameters", ["map.parquet"], [], "map.parquet: a map table; expected a condensed table"),
    (
        "time-histories",
        ["config_sweep.parquet", "config_sweep.parquet"],
        [],
        "a sweep table; expected a detail-time table",
    ),
]


@pytest.mark.parametrize("kind, tables, extra, message", WRONG_TABLES, ids=[w[0] for w in WRONG_TABLES])
def test_figure_of_a_wrong_table_is_one_line_error(small_tables, tmp_path, kind, tables, extra, message):
    r = gearpipe("figure", kind, *(small_tables / t for t in tables), *extra, "--out", tmp_path / "f.png")
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("gearpipe: ") and message in lines[0], r.stderr
    assert not list(tmp_path.iterdir())


def test_output_into_a_reader_that_stops_early_ends_quietly(tmp_path):
    # Reference: a POSIX pipe. 400 case specs (~200 kB) overflow the pipe buffer (64 kB), so the
    # writer is still writing when the reader closes its end after one line, as `head -1` does.
    c = small_config()
    c["studies"]["mean_load"]["vary"]["Tp"] = [round(0.01 * i, 2) for i in range(1, 401)]
    del c["details"]
    cfg = tmp_path / "c.yaml"
    cfg.write_text(yaml.safe_dump(c))
    proc = subprocess.Popen(
        [sys.executable, "-m", "gearpipe", "cases", "--json", "--config", cfg],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    first = proc.stdout.readline()
    proc.stdout.close()
    err = proc.stderr.read().decode()
    assert proc.wait() == 141 and err == "", err
    assert first.startswith(b"mean_load\tTp-0.01\t{")


def test_map_calls_a_transient_record_transient_not_periodic(small_tables, tmp_path):
    # A record the sweep marked `transient` (still leaving an unstable orbit) is no steady state,
    # so the map must not give it the Poincaré class of its section (issue: unstable states
    # reported as steady states). Reference: the sweep's own `attractor` column.
    from gearpipe.tables import read_table, write_table

    sweep = read_table(small_tables / "config_sweep.parquet")
    meta = sweep.attrs["gearpipe"]
    sweep.loc[0, "attractor"] = "transient"
    path = write_table(sweep, tmp_path / "sweep.parquet", "sweep", meta["parameters"])
    r = gearpipe("map", path, "--out", tmp_path / "map.parquet")
    assert r.returncode == 0, r.stderr
    m = pd.read_parquet(tmp_path / "map.parquet")
    assert m.loc[0, "steady_state"] == "transient" and m.loc[0, "period"] >= 1
    assert (m.loc[1:, "steady_state"] != "transient").all()


def test_compile_caches_every_kernel_the_jobs_call(tmp_path):
    # Reference: numba's cache index files, one per compiled function. `gearpipe compile` runs
    # upstream of the sweeps so that no job compiles a kernel itself: every kernel that
    # Python calls (the public ones of gearpipe._kernels and the order pass) must be in the
    # cache afterwards. The Lyapunov kernel, which only states without a period need, was once
    # left out.
    import numba

    from gearpipe import _kernels

    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "cache")}
    r = subprocess.run([sys.executable, "-m", "gearpipe", "compile"], capture_output=True, text=True, env=env)
    assert r.returncode == 0, r.stderr
    cached = {p.name.split("-")[0] for p in (tmp_path / "cache").rglob("*.nbi")}
    kernels = {
        f"_kernels.{name}"
        for name, f in vars(_kernels).items()
        if isinstance(f, numba.core.registry.CPUDispatcher) and not name.startswith("_") and name != "restoring_force"
    }
    assert {"_kernels.sweep_kernel", "_kernels.lyapunov_kernel", "_kernels.monodromy_kernel"} <= kernels
    assert kernels | {"orders._force_pass"} <= cached, sorted(kernels - cached)
    # Each function compiled for one signature: a constant argument (Literal[int]) called from
    # compiled code compiles the callee and its callees again, which once cost 3 s of the 16.
    overloads = collections.Counter(p.name.split("-")[0] for p in (tmp_path / "cache").rglob("*.nbc"))
    assert {name: n for name, n in overloads.items() if n != 1} == {}


def test_every_case_spec_of_the_default_config_is_accepted_as_its_json():
    # Reference: the config's own cases. The rules pass each case to its job as JSON (keys
    # sorted), so a case varying two keys (exact_mesh_damping: load_case and damping_ratio)
    # has its varied values in another order than its name; every spec must still pass the
    # spec check and round-trip to the same case.
    from gearpipe.config import CaseSpec, load_config

    cfg = load_config("config/config.yaml")
    specs = [case for study in cfg.studies.values() for case in study.cases]
    assert any(len(c.varied) > 1 and list(c.varied) != sorted(c.varied) for c in specs)
    for c in specs:
        again = CaseSpec.from_json(c.to_json())
        assert again.name == c.name and again.parameters == c.parameters and again.varied == c.varied


def test_a_case_name_of_many_varied_keys_is_accepted_in_any_order():
    # Reference: case_name itself. Eight varied keys (40320 orders, more than were once tried),
    # most with "_" in the key: a spec whose name lists them in any order is accepted, and a
    # name with a value missing, added or changed is refused.
    import json
    import random

    from conftest import BASELINE

    from gearpipe.config import CaseSpec, case_name
    from gearpipe.errors import GearpipeError

    keys = ("Tp", "xi", "eta", "ea_1", "ka_1", "lpa_1", "lga_1", "phik_1")
    varied = {k: BASELINE[k] for k in keys}
    spec = json.loads(CaseSpec("s", case_name(varied), dict(BASELINE), varied).to_json())
    rng = random.Random(0)
    for _ in range(20):
        name = case_name(dict(rng.sample(list(varied.items()), len(varied))))
        assert CaseSpec.from_json(json.dumps({**spec, "name": name})).name == name
    for wrong in (dict(list(varied.items())[:-1]), {**varied, "phig_1": 0.0}, {**varied, "Tp": 0.3}):
        with pytest.raises(GearpipeError, match="is not the name of the varied values"):
            CaseSpec.from_json(json.dumps({**spec, "name": case_name(wrong)}))
