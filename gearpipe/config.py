"""Workflow configuration: schema check, semantic checks, and the cases of each study.

A config (``config/config.yaml``) declares a ``baseline`` of case parameters, a frequency
``grid``, ``solver`` settings, ``studies`` (each the cartesian product of its ``vary`` values,
the rest at baseline), steady-state ``details`` and optionally ``run_studies`` (the studies to
run, with their details; default all). :func:`load_config` (CLI) and
:func:`parse_config` (Snakefile, after ``snakemake.utils.validate``) turn it into
:class:`WorkflowConfig`; every problem is a one-line :class:`GearpipeError` naming the key.
"""

from __future__ import annotations

import itertools
import json
import math
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Mapping

import yaml

from .contact import GearPair
from .eom import GearPairParameters
from .errors import GearpipeError
from .mesh import HARMONIC_FAMILIES, HarmonicMeshModel, InterpolatedMeshModel, MeshModel
from .sweep import FrequencyGrid, SolverOptions
from .tca.pairs import TcaGearPair, TcaLoadCase

SCHEMA_PATH = Path(__file__).parent / "schemas" / "config.schema.yaml"

#: Unit and meaning of each case parameter (harmonic families by prefix).
PARAMETER_DOCS: dict[str, tuple[str, str]] = {
    "Tp": ("-", "mean pinion load Tp~ = λpm T_p/(b ωn² I_p), Eq. (6f)"),
    "xi": ("-", "mesh damping parameter ξ = λpm² c_m/(2 I_p ωn), Eq. (6d)"),
    "eta": ("-", "system parameter η = λgm² I_p/(λpm² I_g), Eq. (6e)"),
    "lpa": ("-", "amplitude λpa_j of harmonic j of λp~"),
    "lga": ("-", "amplitude λga_j of harmonic j of λg~"),
    "ka": ("-", "amplitude ka_j of harmonic j of k~"),
    "ea": ("-", "amplitude ea_j of harmonic j of e~ (units of b)"),
    "phip": ("rad", "phase φp_j of harmonic j of λp~"),
    "phig": ("rad", "phase φg_j of harmonic j of λg~"),
    "phik": ("rad", "phase φk_j of harmonic j of k~"),
    "phie": ("rad", "phase φe_j of harmonic j of e~"),
    "load_case": ("", "contact-analysis load case (exact-model studies)"),
    "mesh": ("", "mesh model: exact (interpolated contact data) or harmonic_N (its first N harmonics)"),
    "damping_ratio": ("-", "mesh damping ratio ζ = c_m/(2 sqrt(k_mm m_em)) of an exact-model case; its ξ = ζ/(1+η)"),
}
#: What an exact-model study may vary: its damping is the ratio ζ, as in exact.gear_pair.
EXACT_VARY = ("load_case", "mesh", "damping_ratio")
#: Exact-model keys whose values are names.
TEXT_KEYS = ("load_case", "mesh")


def _parameter_rank(key: str) -> tuple:
    """Place of a case parameter in tables: exact-model keys, Tp, xi, eta, then per mesh
    parameter (λp~, λg~, k~, e~) each harmonic's amplitude and phase, then anything else."""
    if key in EXACT_VARY:
        return (0, EXACT_VARY.index(key))
    if key in ("Tp", "xi", "eta"):
        return (1, ("Tp", "xi", "eta").index(key))
    family, _, order = key.rpartition("_")
    prefixes = [p for amp, (phase, _) in HARMONIC_FAMILIES.items() for p in (amp, phase)]
    if family in prefixes and order.isdigit():
        return (2, prefixes.index(family) // 2, int(order), prefixes.index(family) % 2)
    return (3,)


def canonical_parameters(parameters: Mapping) -> dict:
    """``parameters`` in one fixed order, whatever order they were given in (config or JSON)."""
    return dict(sorted(parameters.items(), key=lambda item: _parameter_rank(item[0])))


def mesh_harmonics(kind: str) -> int | None:
    """None for the ``exact`` mesh model, N for ``harmonic_N``; an error otherwise."""
    if kind == "exact":
        return None
    if kind.startswith("harmonic_") and kind[9:].isdigit() and int(kind[9:]) >= 1:
        return int(kind[9:])
    raise GearpipeError(f"mesh must be exact or harmonic_N (N ≥ 1), got {kind!r}")


def _fail(source: str, where: str, message: str) -> GearpipeError:
    return GearpipeError(f"{source}: {where}: {message}" if where else f"{source}: {message}")


@dataclass(frozen=True)
class CaseSpec:
    """Everything needed to compute one case: its parameters, grid and solver settings.

    Attributes
    ----------
    study, name : str
        Study and case name (the ``{study}`` and ``{case}`` wildcards of the workflow).
    parameters : dict
        Full flat case parameters (baseline with the varied values applied), in the order of
        :func:`canonical_parameters`.
    varied : dict
        The values that distinguish this case within its study.
    grid : FrequencyGrid
    solver : SolverOptions
    model : str
        Mesh model kind (``harmonic``).
    """

    study: str
    name: str
    parameters: dict
    varied: dict
    grid: FrequencyGrid = FrequencyGrid()
    solver: SolverOptions = SolverOptions()
    model: str = "harmonic"

    def __post_init__(self):
        # One column order for the case's tables, whether it came from a config or from JSON.
        object.__setattr__(self, "parameters", canonical_parameters(self.parameters))

    def mesh_model(self, condensed=None) -> MeshModel:
        """The case's mesh model; exact-model cases need their ``condensed`` table."""
        if self.model == "harmonic":
            return HarmonicMeshModel.from_parameters(self.parameters)
        exact = InterpolatedMeshModel(*(condensed[c].to_numpy() for c in ("theta", "lambda_p_t", "lambda_g_t", "k_t", "e_t")))
        n = mesh_harmonics(self.parameters.get("mesh", "exact"))
        return exact if n is None else exact.harmonics(n)

    def damping_ratio(self, groups: Mapping) -> float:
        """Mesh damping ratio ζ of an exact-model case: its own if it varies it, else the gear pair's."""
        return float(self.parameters.get("damping_ratio", groups["damping_ratio"]))

    def pair(self, groups: Mapping | None = None) -> GearPairParameters:
        """Eq. (6) groups: the case's own, or for exact-model cases those of its load case
        (``groups``, from the condensed table) with ξ = ζ/(1+η) from the case's damping ratio ζ."""
        if self.model == "exact":
            eta = groups["eta"]
            return GearPairParameters(Tp=groups["Tp"], xi=self.damping_ratio(groups) / (1 + eta), eta=eta)
        p = self.parameters
        return GearPairParameters(Tp=p["Tp"], xi=p["xi"], eta=p["eta"])

    def to_json(self) -> str:
        """Compact JSON of the spec; :meth:`from_json` reads it back."""
        return json.dumps(asdict(self), sort_keys=True, separators=(",", ":"))

    @classmethod
    def from_json(cls, text: str) -> "CaseSpec":
        try:
            d = json.loads(text)
            return cls(
                study=d["study"], name=d["name"], parameters=d["parameters"], varied=d["varied"],
                grid=FrequencyGrid(**d["grid"]), solver=SolverOptions(**d["solver"]), model=d.get("model", "harmonic"),
            )  # fmt: skip
        except (ValueError, KeyError, TypeError) as exc:
            raise GearpipeError(f"case spec is not valid JSON of a case ({exc})") from None


@dataclass(frozen=True)
class Study:
    """A named set of cases: the cartesian product of the ``vary`` values of the config."""

    name: str
    title: str
    varied: tuple[str, ...]
    cases: tuple[CaseSpec, ...]
    continuation: bool = False

    def case(self, name: str) -> CaseSpec:
        for c in self.cases:
            if c.name == name:
                return c
        raise GearpipeError(f"study {self.name} has no case {name!r} (cases: {', '.join(c.name for c in self.cases)})")


@dataclass(frozen=True)
class DetailSpec:
    """Steady-state detail of one case at chosen frequencies of one sweep direction."""

    name: str
    case: CaseSpec
    direction: str
    omegas: tuple[float, ...]


@dataclass(frozen=True)
class WorkflowConfig:
    studies: dict[str, Study]
    details: dict[str, DetailSpec] = field(default_factory=dict)
    gear_pair: GearPair | None = None
    load_cases: dict[str, str] = field(default_factory=dict)
    gear_pairs: dict[str, TcaGearPair] = field(default_factory=dict)
    tca_load_cases: dict[str, TcaLoadCase] = field(default_factory=dict)

    def contact_pair(self, load_case: str) -> GearPair:
        """The gear pair that condenses ``load_case``: ``exact.gear_pair`` for a table of one's
        own TCA program, the declared gear pair for a load case computed by gearpipe's TCA."""
        if load_case in self.tca_load_cases:
            return self.gear_pairs[self.tca_load_cases[load_case].gear_pair].contact_pair()
        if load_case in self.load_cases:
            return self.gear_pair
        raise GearpipeError(f"no load case {load_case!r} under exact.load_cases or exact.tca_load_cases")

    def case(self, study: str, case: str) -> CaseSpec:
        if study not in self.studies:
            raise GearpipeError(f"no study {study!r} (studies: {', '.join(self.studies)})")
        return self.studies[study].case(case)


def omega_text(omega: float) -> str:
    """``omega`` as the shortest ``%g`` text of at least 6 digits that reads back as it exactly.

    Used for detail frequencies in file names and command lines, so that a grid point needing
    more than 6 digits (``%g``) is not cut to a neighbouring number.
    """
    for digits in range(6, 17):
        text = f"{omega:.{digits}g}"
        if float(text) == omega:
            return text
    return repr(float(omega))


def case_name(varied: Mapping[str, float]) -> str:
    """File-name-safe case name such as ``Tp-0.2_xi-0.01``."""
    return "_".join(f"{k}-{v}" if isinstance(v, str) else f"{k}-{float(v):.12g}" for k, v in varied.items())


def _check_finite(node: Any, where: str, source: str) -> None:
    if isinstance(node, Mapping):
        for k, v in node.items():
            _check_finite(v, f"{where}.{k}" if where else str(k), source)
    elif isinstance(node, (list, tuple)):
        for i, v in enumerate(node):
            _check_finite(v, f"{where}[{i}]", source)
    elif isinstance(node, float) and not math.isfinite(node):
        raise _fail(source, where, f"must be a finite number, got {node}")


def _same(a, b) -> bool:
    if isinstance(a, str) or isinstance(b, str):
        return a == b
    return a is not None and math.isclose(a, b)


def _check_vary(vary: Mapping, model: str, load_cases: Mapping, where: str, source: str) -> None:
    """Varied keys and values allowed for the study's mesh model."""
    for key, values in vary.items():
        if model == "exact" and key not in EXACT_VARY:
            hint = " (damping: vary damping_ratio ζ; ξ = ζ/(1+η) follows)" if key == "xi" else ""
            raise _fail(source, f"{where}.vary.{key}", f"exact-model studies vary only {', '.join(EXACT_VARY)}{hint}")
        texts = key in TEXT_KEYS
        if model == "harmonic" and key in EXACT_VARY:
            hint = " (harmonic studies set the damping as xi, Eq. 6d)" if key == "damping_ratio" else ""
            raise _fail(source, f"{where}.vary.{key}", f"only exact-model studies (model: exact) vary this{hint}")
        for v in values:
            if texts != isinstance(v, str):
                raise _fail(source, f"{where}.vary.{key}", f"{v!r} should be {'a name' if texts else 'a number'}")
            if key == "load_case" and v not in load_cases:
                raise _fail(source, f"{where}.vary.load_case", f"no load case {v!r} under exact.load_cases or exact.tca_load_cases")
            if key == "mesh":
                _with_context(source, f"{where}.vary.mesh", lambda: mesh_harmonics(v))
            if key in ("xi", "damping_ratio") and v < 0:
                raise _fail(source, f"{where}.vary.{key}", f"{key} must be ≥ 0, got {v}")
    if model == "exact" and "load_case" not in vary:
        raise _fail(source, f"{where}.vary", "an exact-model study must vary load_case")


def _check_parameters(params: Mapping[str, float], where: str, source: str) -> None:
    if params["xi"] < 0:
        raise _fail(source, where, f"xi must be ≥ 0, got {params['xi']}")
    if params["eta"] <= 0:
        raise _fail(source, where, f"eta must be > 0, got {params['eta']}")
    for prefix, (_, name) in HARMONIC_FAMILIES.items():
        if prefix == "ea":
            continue
        total = sum(abs(v) for k, v in params.items() if k.startswith(prefix + "_"))
        if total >= 1:
            raise _fail(source, where, f"the {prefix}_j amplitudes add up to {total:g} ≥ 1, so {name}~ would reach 0")


def _with_context(source: str, where: str, build):
    try:
        return build()
    except GearpipeError as exc:
        raise _fail(source, where, str(exc)) from None
    except TypeError as exc:
        raise _fail(source, where, f"unexpected setting ({exc})") from None


def check_schema(config: Mapping, source: str = "config") -> None:
    """Check ``config`` against the JSON schema; raise a one-line error naming the key."""
    import jsonschema

    schema = yaml.safe_load(SCHEMA_PATH.read_text())
    errors = sorted(jsonschema.Draft202012Validator(schema).iter_errors(config), key=lambda e: list(e.absolute_path))
    if errors:
        e = errors[0]
        where = ".".join(str(p) for p in e.absolute_path)
        message = e.message
        if "propertyNames" in e.relative_schema_path:
            message = f"unknown key {e.instance!r}"
        elif e.validator == "additionalProperties" and e.validator_value is False:
            unknown = sorted(set(e.instance) - set(e.schema.get("properties", {})))
            message = f"unknown key {unknown[0]!r}" + (f" (allowed: {', '.join(e.schema['properties'])})" if e.schema.get("properties") else "")
        elif e.validator == "unevaluatedProperties":
            message = f"unknown key {_unevaluated_key(e.message)!r}"
        raise _fail(source, where, message)


def _unevaluated_key(message: str) -> str:
    """The first key jsonschema names in an unevaluatedProperties message."""
    import re

    found = re.search(r"'([^']*)'", message)
    return found.group(1) if found else message


def parse_config(config: Mapping, source: str = "config") -> WorkflowConfig:
    """Build the studies and details of a schema-valid ``config``, checking values."""
    _check_finite(config, "", source)
    baseline = dict(config["baseline"])
    base_grid = dict(config.get("grid", {}))
    base_solver = dict(config.get("solver", {}))
    studies = {}
    for sname, s in config["studies"].items():
        where = f"studies.{sname}"
        grid = _with_context(source, f"{where}.grid", lambda: FrequencyGrid(**{**base_grid, **s.get("grid", {})}))
        solver = _with_context(source, f"{where}.solver", lambda: SolverOptions(**{**base_solver, **s.get("solver", {})}))
        names = tuple(s["vary"])
        model = s.get("model", "harmonic")
        _check_vary(s["vary"], model, _load_case_names(config.get("exact", {})), where, source)
        if model == "exact" and "tie" in s:
            raise _fail(source, f"{where}.tie", "exact-model studies take their mesh parameters from the contact tables: "
                        "nothing to tie")  # fmt: skip
        cases = []
        for values in itertools.product(*(s["vary"][n] for n in names)):
            varied = {n: v if isinstance(v, str) else float(v) for n, v in zip(names, values)}
            if model == "exact":
                name = case_name(varied)
                cases.append(CaseSpec(sname, name, dict(varied), varied, grid, solver, model))
                continue
            params = {**baseline, **varied}
            for target, src in s.get("tie", {}).items():
                if src not in params:
                    raise _fail(source, f"{where}.tie.{target}", f"ties to {src!r}, which the case does not have")
                params[target] = params[src]
            name = case_name(varied)
            _check_parameters(params, f"{where} case {name}", source)
            cases.append(CaseSpec(sname, name, params, varied, grid, solver, model))
        if len({c.name for c in cases}) != len(cases):
            raise _fail(source, f"{where}.vary", "lists a value twice")
        studies[sname] = Study(sname, s.get("title", sname.replace("_", " ")), names, tuple(cases),
                               bool(s.get("continuation", False)))  # fmt: skip
    details = {}
    for dname, d in config.get("details", {}).items():
        where = f"details.{dname}"
        if d["study"] not in studies:
            raise _fail(source, f"{where}.study", f"no study {d['study']!r}")
        study = studies[d["study"]]
        wanted = d.get("case", {})
        match = [c for c in study.cases if all(_same(c.parameters.get(k), v) for k, v in wanted.items())]
        if "case" in d and len(match) != 1:
            raise _fail(source, f"{where}.case", f"matches {len(match)} cases of study {study.name}, not one")
        direction = d.get("direction", "up")
        grid = study.cases[0].grid.values()
        omegas = []
        for w in d["omega"]:
            nearest = float(grid[abs(grid - w).argmin()])
            if abs(nearest - w) > 1e-9:
                raise _fail(source, f"{where}.omega", f"{w} is not on the study's frequency grid (nearest {nearest:g})")
            omegas.append(nearest)
        for c in match:
            name = dname if "case" in d else f"{dname}-{c.name}"
            details[name] = DetailSpec(name, c, direction, tuple(omegas))
    if "run_studies" in config:  # only these, with their details (the rest stays checked)
        run = config["run_studies"]
        for name in run:
            if name not in studies:
                raise _fail(source, "run_studies", f"no study {name!r} (studies: {', '.join(studies)})")
        studies = {name: studies[name] for name in run}
        details = {name: d for name, d in details.items() if d.case.study in studies}
    exact = config.get("exact")
    pair = _with_context(source, "exact.gear_pair", lambda: GearPair.from_config(exact["gear_pair"])) if exact else None
    gear_pairs, tca_load_cases = _tca_section(exact or {}, source)
    return WorkflowConfig(studies, details, pair, dict(exact.get("load_cases", {})) if exact else {}, gear_pairs, tca_load_cases)


def _load_case_names(exact: Mapping) -> set[str]:
    """Names of the load cases of both kinds: tables of one's own TCA program and gearpipe's TCA."""
    return set(exact.get("load_cases", {})) | set(exact.get("tca_load_cases", {}))


def _tca_section(exact: Mapping, source: str) -> tuple[dict[str, TcaGearPair], dict[str, TcaLoadCase]]:
    """Gear pairs declared by geometry and their load cases, checked (geometry included)."""
    if exact and not exact.get("load_cases") and not exact.get("tca_load_cases"):
        raise _fail(source, "exact", "give load_cases (contact tables) or tca_load_cases (gear pairs by geometry)")
    pairs = {name: _with_context(source, "", lambda: TcaGearPair.from_mapping(entry, f"exact.gear_pairs.{name}"))
             for name, entry in exact.get("gear_pairs", {}).items()}  # fmt: skip
    cases = {}
    for name, c in exact.get("tca_load_cases", {}).items():
        where = f"exact.tca_load_cases.{name}"
        if name in exact.get("load_cases", {}):
            raise _fail(source, where, "also a name under exact.load_cases; load-case names must be unique")
        if c["gear_pair"] not in pairs:
            raise _fail(source, f"{where}.gear_pair", f"no gear pair {c['gear_pair']!r} under exact.gear_pairs")
        if not c["pinion_torque"] > 0:
            raise _fail(source, f"{where}.pinion_torque", f"{c['pinion_torque']:g} N m is not positive")
        cases[name] = TcaLoadCase(name, c["gear_pair"], float(c["pinion_torque"]))
    return pairs, cases


def load_config(path: str | Path) -> WorkflowConfig:
    """Read, schema-check and parse a config file."""
    path = Path(path)
    try:
        config = yaml.safe_load(path.read_text())
    except OSError as exc:
        raise GearpipeError(f"{path}: cannot read ({exc.strerror})") from None
    except yaml.YAMLError as exc:
        raise GearpipeError(f"{path}: not valid YAML ({str(exc).splitlines()[0]})") from None
    if not isinstance(config, dict):
        raise GearpipeError(f"{path}: expected a mapping of settings")
    check_schema(config, str(path))
    return parse_config(config, str(path))
