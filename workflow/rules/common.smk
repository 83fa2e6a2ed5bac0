# Config check and the helpers that map wildcards to cases.
import os
import shlex
import sys

import gearpipe.config
from gearpipe.errors import GearpipeError

def checked_config(config):
    for path in workflow.configfiles:  # Snakemake's own reader keeps the last of duplicate keys
        gearpipe.config.read_yaml(path)
    try:
        validate(config, str(gearpipe.config.SCHEMA_PATH))
    except WorkflowError:
        gearpipe.config.check_schema(config, source="config")  # the same check, said in one line
        raise
    wf = gearpipe.config.parse_config(config, source="config")
    gearpipe.config.check_inputs(wf, source="config")
    return wf


try:
    WF = checked_config(config)
except GearpipeError as exc:
    raise WorkflowError(str(exc)) from None

# Jobs run "python -m gearpipe" with the interpreter that runs Snakemake: its folder goes first
# on PATH, so no activation is needed (also in cluster jobs, which re-read this file).
shell.prefix(f'set -euo pipefail; export PATH={shlex.quote(os.path.dirname(sys.executable))}:"$PATH"; ')
RESULTS = "results"


wildcard_constraints:
    study="[A-Za-z][A-Za-z0-9_]*",
    case="[A-Za-z0-9_.+-]+",
    detail="[A-Za-z][A-Za-z0-9_.+-]*",
    load_case="[A-Za-z][A-Za-z0-9_]*",
    omega="[0-9]+(\\.[0-9]+)?",


def case_spec(wildcards):
    return WF.case(wildcards.study, wildcards.case).to_json()


def study_sweeps(wildcards):
    study = WF.studies[wildcards.study]
    return [f"{RESULTS}/{study.name}/sweeps/{c.name}.parquet" for c in study.cases]


def detail_case(wildcards):
    return WF.details[wildcards.detail].case


def condensed_table(case):
    """The condensed table an exact-model case needs (none for a harmonic case)."""
    if case.model != "exact":
        return []
    return [f"{RESULTS}/exact/condensed/{case.parameters['load_case']}.parquet"]


def condensed_arg(paths):
    """``--condensed TABLE`` as a list, so that ``{params.condensed:q}`` quotes each word."""
    return ["--condensed", paths[0]] if paths else []


def gear_pair_json(wildcards):
    import json

    return json.dumps(config["exact"]["gear_pair"], separators=(",", ":"))


def all_outputs():
    out = [f"{RESULTS}/figures/dead_zone.png"]
    for study in WF.studies:
        out += [f"{RESULTS}/{study}/{fig}.png" for fig in ("frequency_response", "steady_state_map", "impact_map")]
        if WF.studies[study].continuation:
            out += [f"{RESULTS}/{study}/stability/{c.name}.png" for c in WF.studies[study].cases]
    if any(c.model == "exact" for s in WF.studies.values() for c in s.cases):
        out.append(f"{RESULTS}/exact/mesh_parameters.png")
    for name, d in WF.details.items():
        out.append(f"{RESULTS}/details/{name}/time_histories.png")
        out += [f"{RESULTS}/details/{name}/steady_state_omega-{gearpipe.config.omega_text(w)}.png" for w in d.omegas]
    return out
