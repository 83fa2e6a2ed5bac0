"""Workflow configuration: schema check, semantic checks, and the cases of each study.

A config (``config/config.yaml``) declares a ``baseline`` of case parameters, a frequency
``grid``, ``solver`` and ``continuation`` settings, ``studies`` (each the cartesian product of its ``vary`` values,
the rest at baseline), steady-state ``details`` and optionally ``run_studies`` (the studies to
run, with their details; default all). :func:`load_config` (CLI) and
:func:`parse_config` (Snakefile, after ``snakemake.utils.validate``) turn it into
:class:`WorkflowConfig`; every problem is a one-line :class:`GearpipeError` naming the key.
"""

from __future__ import annotations

import itertools
import json
import math
import re
from collections.abc import Mapping
from dataclasses import asdict, dataclass, field, fields
from functools import cached_property, lru_cache
from pathlib import Path
from typing import TYPE_CHECKING, Any

import yaml

from .eom import GearPairParameters
from .errors import GearpipeError
from .mesh import (
    HARMONIC_FAMILIES,
    MEAN_KEYS,
    HarmonicMeshModel,
    MeshModel,
    TwoFlankMesh,
    check_harmonic_order,
)
from .options import ContinuationOptions, FrequencyGrid, SolverOptions
from .tables import non_finite
from .tca.contact import CONFLICT_MARKERS, GearPair

if TYPE_CHECKING:  # imported where used: a case spec read by a job needs neither numba nor scipy
    from .tca.pairs import TcaGearPair, TcaLoadCase

SCHEMA_PATH = Path(__file__).parent / "schemas" / "config.schema.yaml"

#: Coast-flank parameters (docs/model.md §4a) are the keys of the ``coast:`` block with this prefix.
COAST = "coast."
#: What an exact-model study may vary: its damping is the ratio ζ, as in exact.gear_pair.
EXACT_VARY = ("load_case", "mesh", "damping_ratio")
#: The workflow's groups table of load case NAME is results/exact/condensed/NAME_groups.parquet,
#: next to its condensed table NAME.parquet: no load case may be named NAME_groups.
GROUPS_SUFFIX = "_groups"
#: Exact-model keys whose values are names.
TEXT_KEYS = ("load_case", "mesh")


def _parameter_rank(key: str) -> tuple:
    """Place of a case parameter in tables: exact-model keys, Tp, xi, eta, then per mesh
    parameter (λp~, λg~, k~, e~) each harmonic's amplitude and phase, then the coast flank's
    (``coast.<key>``: its means, then its harmonics in the same order), then anything else."""
    if key in EXACT_VARY:
        return (0, EXACT_VARY.index(key))
    if key in ("Tp", "xi", "eta"):
        return (1, ("Tp", "xi", "eta").index(key))
    if key.startswith(COAST):
        rest = key[len(COAST) :]
        if rest in MEAN_KEYS:
            return (3, 0, list(MEAN_KEYS).index(rest))
        inner = _parameter_rank(rest)
        return (3, 1, *inner) if inner[0] == 2 else (4,)
    family, _, order = key.rpartition("_")
    prefixes = [p for amp, (phase, _) in HARMONIC_FAMILIES.items() for p in (amp, phase)]
    if family in prefixes and order.isdigit():
        return (2, prefixes.index(family) // 2, int(order), prefixes.index(family) % 2)
    return (4,)


def canonical_parameters(parameters: Mapping) -> dict:
    """``parameters`` in one fixed order, whatever order they were given in (config or JSON)."""
    return dict(sorted(parameters.items(), key=lambda item: _parameter_rank(item[0])))


def flatten_coast(params: Mapping) -> dict:
    """Case parameters with a nested ``coast:`` block as flat ``coast.<key>`` entries."""
    out = {k: v for k, v in params.items() if k != "coast"}
    out.update({COAST + k: v for k, v in params.get("coast", {}).items()})
    return out


def coast_parameters(params: Mapping) -> dict:
    """The ``coast.<key>`` entries of flat case parameters, without the prefix."""
    return {k[len(COAST) :]: v for k, v in params.items() if k.startswith(COAST)}


def _check_resolution(params: Mapping, steps_per_period: int) -> None:
    """Raise naming the key if either flank has a harmonic ``steps_per_period`` cannot follow
    (the coast flank's own keys named ``coast.<key>``)."""
    HarmonicMeshModel.from_parameters(params).check_resolution(steps_per_period)
    try:
        HarmonicMeshModel.from_parameters(coast_parameters(params)).check_resolution(steps_per_period)
    except GearpipeError as exc:
        raise GearpipeError(COAST + str(exc)) from None


def harmonic_mesh(params: Mapping) -> MeshModel:
    """Mesh model of flat harmonic case parameters: one flank, or two when any coast-flank
    parameter is given (the others then take the drive-flank value, the means 1)."""
    drive = HarmonicMeshModel.from_parameters(params)
    coast = coast_parameters(params)
    if not coast:
        return drive
    means = {k: v for k, v in coast.items() if k in MEAN_KEYS}
    terms = {**params, **{k: v for k, v in coast.items() if k not in MEAN_KEYS}}
    return TwoFlankMesh(drive, HarmonicMeshModel.from_parameters(terms, means))


def resolved_parameters(params: Mapping) -> dict:
    """Case parameters as the solver sees them: numbers as floats, ``mesh`` as its number of
    harmonics (``harmonic_01`` is ``harmonic_1``), so that two names of one case compare equal."""
    out = {}
    for k, v in params.items():
        if k == "mesh" and isinstance(v, str):
            out[k] = mesh_harmonics(v)
        else:
            out[k] = v if isinstance(v, str) else float(v) + 0.0  # -0.0 is 0.0
    return out


def mesh_harmonics(kind: str) -> int | None:
    """None for the ``exact`` mesh model, N for ``harmonic_N``; an error otherwise."""
    if kind == "exact":
        return None
    if kind.startswith("harmonic_") and kind[9:].isdigit() and int(kind[9:]) >= 1:
        return int(kind[9:])
    raise GearpipeError(f"mesh must be exact or harmonic_N (N ≥ 1), got {kind!r}")


class _DuplicateKey(Exception):
    def __init__(self, key, line: int, first: int):
        super().__init__(
            f"line {line}: duplicate key {key!r} (first given at line {first}); the file must give it once"
        )


class _UniqueKeyLoader(yaml.SafeLoader):
    """SafeLoader that refuses a key given twice in one mapping (PyYAML keeps the last)."""

    def construct_mapping(self, node, deep=False):
        seen = {}
        for key_node, _ in node.value if isinstance(node, yaml.MappingNode) else ():
            if key_node.tag == "tag:yaml.org,2002:merge":  # "<<: *anchor" may be overridden: not a duplicate
                continue
            key = self.construct_object(key_node, deep=True)
            try:
                if key in seen:
                    raise _DuplicateKey(key, key_node.start_mark.line + 1, seen[key])
                seen[key] = key_node.start_mark.line + 1
            except TypeError:  # an unhashable key: the base class reports it
                continue
        return super().construct_mapping(node, deep=deep)


def read_yaml(path: str | Path):
    """Parse a YAML (or JSON) file, refusing duplicate keys; a one-line error names the file and line."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8-sig")
        marker = next((i for i, line in enumerate(text.splitlines(), 1) if line.startswith(CONFLICT_MARKERS)), None)
        if marker:
            raise GearpipeError(f"{path}: line {marker}: a merge conflict marker; resolve the merge")
        return yaml.load(text, Loader=_UniqueKeyLoader)  # noqa: S506 - a SafeLoader
    except OSError as exc:
        raise GearpipeError(f"{path}: cannot read ({exc.strerror})") from None
    except _DuplicateKey as exc:
        raise GearpipeError(f"{path}: {exc}") from None
    except UnicodeDecodeError as exc:
        raise GearpipeError(f"{path}: not UTF-8 text (byte {exc.start})") from None
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        where = f"line {mark.line + 1}: " if mark else ""
        if isinstance(exc, yaml.composer.ComposerError) and exc.problem == "but found another document":
            raise GearpipeError(
                f"{path}: {where}a second YAML document (after '---'); a config holds one document: remove the "
                "separator and merge the settings, or give each document its own file"
            ) from None
        raise GearpipeError(f"{path}: {where}not valid YAML ({exc.problem or exc.context})") from None
    except yaml.YAMLError as exc:
        raise GearpipeError(f"{path}: not valid YAML ({str(exc).splitlines()[0]})") from None


def _unique_pairs(pairs):
    out = {}
    for key, value in pairs:
        if key in out:
            raise ValueError(f"duplicate key {key!r}")
        out[key] = value
    return out


def read_json(text: str):
    """Parse JSON text, refusing duplicate keys (``json`` keeps the last) with ValueError."""
    return json.loads(text, object_pairs_hook=_unique_pairs)


def _fail(source: str, where: str, message: str) -> GearpipeError:
    return GearpipeError(": ".join(part for part in (source, where, message) if part))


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
        Mesh model kind: ``harmonic`` (its parameters), or ``exact`` (the condensed table of
        its load case: see :class:`gearpipe.case.Case`).
    continuation : ContinuationOptions
        Step control of the case's continuation (studies with ``continuation: true``).
    """

    study: str
    name: str
    parameters: dict
    varied: dict
    grid: FrequencyGrid = FrequencyGrid()
    solver: SolverOptions = SolverOptions()
    model: str = "harmonic"
    continuation: ContinuationOptions = ContinuationOptions()

    def __post_init__(self):
        # One column order for the case's tables, whether it came from a config or from JSON.
        object.__setattr__(self, "parameters", canonical_parameters(self.parameters))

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

    @property
    def sweep_key(self) -> str:
        """What decides the case's sweep, Poincaré and order tables (:func:`sweep_key`): two
        cases with the same key have the same tables, but for the names their metadata records."""
        return sweep_key(self.model, self.parameters, vars(self.grid), vars(self.solver))

    def to_json(self) -> str:
        """Compact JSON of the spec; :meth:`from_json` reads it back."""
        return json.dumps(asdict(self), sort_keys=True, separators=(",", ":"))

    @classmethod
    def from_json(cls, text: str) -> CaseSpec:
        """The spec of ``text`` (what :meth:`to_json` writes), checked as the config checks its
        cases' names and structure: a one-line error names the key at fault and what it must be."""
        try:
            d = read_json(text)
        except (ValueError, TypeError) as exc:
            raise GearpipeError(f"case spec is not valid JSON ({exc})") from None

        def fail(message):
            return GearpipeError(f"case spec: {message}")

        if not isinstance(d, dict):
            raise fail(
                f"expected a JSON object with the keys {', '.join(SPEC_KEYS)}, got {_json_type(d)} {json.dumps(d)}"[
                    :300
                ]
            )
        for key in d:
            if key not in SPEC_KEYS:
                raise fail(f"unknown key {key!r} (known: {', '.join(SPEC_KEYS)})")
        for key in SPEC_REQUIRED:
            if key not in d:
                raise fail(f"missing key {key!r} (a case spec has {', '.join(SPEC_REQUIRED)})")
        for key in ("parameters", "varied", "grid", "solver", "continuation"):
            if key in d and not isinstance(d[key], dict):
                raise fail(
                    f"{key}: expected a JSON object (name: value), got {_json_type(d[key])} {json.dumps(d[key])}"[:300]
                )
        for key in ("study", "name", "model"):
            if key in d and not isinstance(d[key], str):
                raise fail(f"{key}: expected a string, got {_json_type(d[key])} {json.dumps(d[key])}")
        if not re.fullmatch(NAME_PATTERN, d["study"]):
            raise fail(f"study: {d['study']!r} is not a valid name: {NAME_RULE}")
        varied = d["varied"]
        if not varied:
            raise fail("varied: empty; a case has the values that distinguish it within its study")
        for key, value in varied.items():
            if key not in d["parameters"] or not _same(d["parameters"][key], value):
                raise fail(
                    f"varied.{key}: {value!r} is not the case's parameters.{key} "
                    f"({d['parameters'].get(key, 'missing')!r}); a varied value is one of its parameters"
                )
        # The name lists the varied values in the study's order, which a spec's JSON object
        # (keys sorted) does not keep: any order of them makes the name.
        if not _joins(d["name"], [case_name({k: v}) for k, v in varied.items()]):
            raise fail(f"name: {d['name']!r} is not the name of the varied values, {case_name(varied)!r}")
        options = {}
        for key, klass in (("grid", FrequencyGrid), ("solver", SolverOptions), ("continuation", ContinuationOptions)):
            given = d.get(key, {})
            known = [f.name for f in fields(klass)]
            for k in given:
                if k not in known:
                    raise fail(f"{key}.{k}: unknown key (known: {', '.join(known)})")
            try:
                options[key] = klass(**given)
            except GearpipeError as exc:
                raise fail(f"{key}: {exc}") from None
        return cls(
            study=d["study"],
            name=d["name"],
            parameters=d["parameters"],
            varied=varied,
            model=d.get("model", "harmonic"),
            **options,
        )


def _json_type(value) -> str:
    """The JSON name of the type of ``value`` (for messages)."""
    names = {dict: "an object", list: "an array", str: "a string", bool: "a boolean", type(None): "null"}
    return names.get(type(value), "a number")


#: The keys of a case spec's JSON (:meth:`CaseSpec.to_json`), and those it must have.
SPEC_KEYS = ("study", "name", "model", "parameters", "varied", "grid", "solver", "continuation")
SPEC_REQUIRED = ("study", "name", "parameters", "varied", "grid", "solver")


def sweep_key(model: str, parameters: Mapping, grid: Mapping, solver: Mapping) -> str:
    """The mesh model, flat parameters, grid and solver settings of a case as one JSON text:
    everything its sweeps depend on (the load case's condensed table comes from its parameters),
    and nothing they do not (study, case and varied names, continuation settings). The same from
    a :class:`CaseSpec` and from the metadata of the tables it wrote."""
    return json.dumps(
        {"model": model, "parameters": dict(parameters), "grid": dict(grid), "solver": dict(solver)}, sort_keys=True
    )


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
    #: The ``details`` entry of the config it comes from (an entry without ``case`` gives one
    #: detail per case of its study).
    entry: str = ""


@dataclass(frozen=True)
class WorkflowConfig:
    studies: dict[str, Study]
    details: dict[str, DetailSpec] = field(default_factory=dict)
    gear_pair: GearPair | None = None
    load_cases: dict[str, str] = field(default_factory=dict)
    #: Coast-flank contact table of the load cases that name one (docs/model.md §4a).
    coast_tables: dict[str, str] = field(default_factory=dict)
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

    def sweep_source(self, study: str, case: str) -> CaseSpec | None:
        """The case of another study whose sweep, Poincaré and order tables this one takes,
        relabelled (``gearpipe copy-sweep``), instead of sweeping again; None when it sweeps
        itself.

        Studies vary one thing about a shared baseline, so the baseline case recurs. Of the
        cases with one :attr:`CaseSpec.sweep_key`, the first of a study with continuation
        sweeps (its job continues the branches too, so every case of such a study sweeps
        itself), else the first in the config's order; the others take its tables.
        """
        spec = self.case(study, case)
        if self.studies[study].continuation:
            return None
        source = self._sweep_sources[spec.sweep_key]
        return None if (source.study, source.name) == (spec.study, spec.name) else source

    @cached_property
    def _sweep_sources(self) -> dict[str, CaseSpec]:
        """The case that sweeps, by :attr:`CaseSpec.sweep_key` (see :meth:`sweep_source`)."""
        studies = sorted(self.studies.values(), key=lambda s: not s.continuation)  # stable: config order kept
        sources: dict[str, CaseSpec] = {}
        for c in (c for s in studies for c in s.cases):
            sources.setdefault(c.sweep_key, c)
        return sources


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


def _joins(name: str, pieces: list[str]) -> bool:
    """Whether ``name`` is all of ``pieces``, each once, in some order, joined by "_" (as
    :func:`case_name` joins them; a piece may hold "_" itself, so the name is matched from the
    front, piece by piece)."""
    if not pieces:
        return name == ""
    for i, piece in enumerate(pieces):
        rest = pieces[:i] + pieces[i + 1 :]
        if name == piece and not rest:
            return True
        if name.startswith(piece + "_") and rest and _joins(name[len(piece) + 1 :], rest):
            return True
    return False


def case_name(varied: Mapping[str, float]) -> str:
    """File-name-safe case name such as ``Tp-0.2_xi-0.01``."""
    return "_".join(f"{k}-{v}" if isinstance(v, str) else f"{k}-{float(v):.12g}" for k, v in varied.items())


def _check_finite(node: Any, source: str) -> None:
    hit = non_finite(node)
    if hit:
        raise _fail(source, hit[0], f"must be a finite number, got {hit[1]}")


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
                raise _fail(
                    source,
                    f"{where}.vary.load_case",
                    f"no load case {v!r} under exact.load_cases or exact.tca_load_cases",
                )
            if key == "mesh":
                _with_context(source, f"{where}.vary.mesh", lambda: mesh_harmonics(v))
            if key in ("xi", "damping_ratio") and v < 0:
                raise _fail(source, f"{where}.vary.{key}", f"{key} must be ≥ 0, got {v}")
            if not texts:  # a negative damping was refused just above
                _with_context(source, f"{where}.vary", lambda: _check_range(key, v))
    if model == "exact" and "load_case" not in vary:
        raise _fail(source, f"{where}.vary", "an exact-model study must vary load_case")


#: A flat case parameter (``coast.<key>`` for the coast block's): the schema's ``parameter_name``.
PARAMETER_PATTERN = r"^(Tp|xi|eta|(coast\.)?(lpa|lga|ka|ea|phip|phig|phik|phie)_[1-9][0-9]*|coast\.(lpm|lgm|km))$"
#: Plausible magnitudes of the dimensionless case parameters (docs/config.md, "Parameter
#: ranges"): a value outside is a slip (a dimensional value, a wrong exponent), refused by name
#: before any job runs. Key (or family prefix of ``KEY_j``) -> (low, high, what); ``low``
#: inclusive unless the key's text says "> ".
PARAMETER_RANGES = {
    "Tp": (-100.0, 100.0, "|Tp| ≤ 100 (a static deflection of up to ~100 b)"),
    "xi": (0.0, 10.0, "0 ≤ xi ≤ 10"),
    "eta": (1e-3, 1e3, "1e-3 ≤ eta ≤ 1e3 (a ratio of the members' inertias)"),
    "damping_ratio": (0.0, 10.0, "0 ≤ damping_ratio ≤ 10"),
    "ea": (-100.0, 100.0, "|ea_j| ≤ 100 (in units of the backlash b)"),
    "phase": (-1e3, 1e3, "|phase| ≤ 1000 rad"),
    "mean": (1e-3, 100.0, "1e-3 ≤ coast mean ≤ 100 (relative to the drive flank's 1)"),
}


def _range_of(key: str):
    """The (low, high, what) of :data:`PARAMETER_RANGES` a flat parameter falls under, or None."""
    bare = key[len(COAST) :] if key.startswith(COAST) else key
    if bare in PARAMETER_RANGES:
        return PARAMETER_RANGES[bare]
    if bare in MEAN_KEYS:
        return PARAMETER_RANGES["mean"]
    family = bare.rpartition("_")[0]
    if family == "ea":
        return PARAMETER_RANGES["ea"]
    if family in {phase for phase, _ in HARMONIC_FAMILIES.values()}:
        return PARAMETER_RANGES["phase"]
    return None  # lpa, lga, ka: their sums are bounded by 1 (_check_parameters)


def _check_range(key: str, value: float) -> None:
    bounds = _range_of(key)
    if bounds is not None and not bounds[0] <= value <= bounds[1]:
        raise GearpipeError(f"{key}: {value!r} is outside the plausible range {bounds[2]}")


def _check_ranges(params: Mapping) -> None:
    for key, value in params.items():
        if not isinstance(value, str):
            _check_range(key, value)


def rate_bound(params: Mapping, model: str = "harmonic") -> float:
    """An upper bound of the fastest free motion of a case's Eq. (6a) (the rate that
    :class:`gearpipe.integrate.Discretisation` resolves with 16 steps per cycle) from its
    parameters: c/2 + sqrt(c²/4 + s) with c = 2ξΛ², s = Λ² K/(1+η), Λ² = λp~² + η λg~² and K
    the largest k~ over both flanks. An exact-model case's is an estimate at λ~ = k~ = 1
    (ξ(1+η) = ζ); its condensed table gives the rate itself when the job starts."""
    if model == "exact":
        z = float(params.get("damping_ratio", 0.0))
        return z + math.sqrt(z * z + 1.0)
    coast = coast_parameters(params)

    def most(prefix, mean_key):
        drive = 1.0 + sum(abs(v) for k, v in params.items() if k.startswith(prefix + "_"))
        terms = sum(abs(v) for k, v in {**params, **coast}.items() if k.startswith(prefix + "_"))
        return max(drive, float(coast.get(mean_key, 1.0)) + terms) if coast else drive

    lp, lg, k = most("lpa", "lpm"), most("lga", "lgm"), most("ka", "km")
    xi, eta = float(params["xi"]), float(params["eta"])
    lam2 = lp * lp + eta * lg * lg
    c, st = 2.0 * xi * lam2, lam2 * k / (1.0 + eta)
    return 0.5 * c + math.sqrt(0.25 * c * c + st)


#: What the parameters of an exact-model case may hold, and whether each is a name.
EXACT_PARAMETERS = {"load_case": True, "mesh": True, "damping_ratio": False}
MODELS = ("harmonic", "exact")


def check_case_parameters(params: Mapping, model: str = "harmonic", steps_per_period: int | None = None) -> None:
    """Raise a one-line :class:`GearpipeError` naming the parameter, its value and what is
    allowed unless ``params`` (flat, as a :class:`CaseSpec` holds them) are those of a case of
    the mesh ``model``: known names, finite numbers (names for load_case and mesh), xi ≥ 0,
    eta > 0, harmonic amplitudes that keep λp~, λg~, k~ positive on both flanks, and (with
    ``steps_per_period``) harmonics the integrator resolves. The config's cases, ``--spec`` JSON
    and :meth:`gearpipe.case.Case.from_spec` all pass through this one check."""
    if model not in MODELS:
        raise GearpipeError(f"model: must be one of {', '.join(MODELS)}, got {model!r}")
    if not isinstance(params, Mapping):
        raise GearpipeError(f"parameters: expected a mapping of parameter names to values, got {params!r}")
    for key, value in params.items():
        if model == "exact":
            if key not in EXACT_PARAMETERS:
                raise GearpipeError(
                    f"{key}: not a parameter of an exact-model case (allowed: {', '.join(EXACT_PARAMETERS)})"
                )
            text = EXACT_PARAMETERS[key]
        else:
            if not isinstance(key, str) or not re.fullmatch(PARAMETER_PATTERN, key):
                raise GearpipeError(
                    f"{key}: unknown parameter (allowed: Tp, xi, eta and harmonic terms such as ka_1, phik_1, coast.km)"
                )
            text = False
        if text:
            if not isinstance(value, str):
                raise GearpipeError(f"{key}: {value!r} ({type(value).__name__}) should be a name")
            continue
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise GearpipeError(f"{key}: {value!r} ({type(value).__name__}) should be a number")
        if not math.isfinite(value):
            raise GearpipeError(f"{key}: must be a finite number, got {value}")
    if model == "exact":
        if "load_case" not in params:
            raise GearpipeError("load_case: required for an exact-model case")
        mesh_harmonics(params.get("mesh", "exact"))
        if params.get("damping_ratio", 0) < 0:
            raise GearpipeError(f"damping_ratio must be ≥ 0, got {params['damping_ratio']}")
        _check_ranges(params)
        return
    for key in ("Tp", "xi", "eta"):
        if key not in params:
            raise GearpipeError(f"{key}: required (a case needs Tp, xi and eta)")
    _check_parameters(params)
    _check_ranges(params)
    if steps_per_period is not None:
        _check_resolution(params, steps_per_period)


def _value_text(v) -> str:
    """A value as case names and file names give it (12 significant digits)."""
    return v if isinstance(v, str) else f"{float(v):.12g}"


def check_distinct(values, where: str, source: str, how: str) -> None:
    """Raise naming both values if two of ``values`` are one value as ``how`` gives them (12 digits)."""
    seen = {}
    for v in values:
        key = _value_text(v) if isinstance(v, (str, int, float)) else repr(v)
        if key in seen:
            same = f"{v!r}" if repr(seen[key]) == repr(v) else f"{seen[key]!r} and {v!r} are one value {how}"
            raise _fail(source, where, f"lists a value twice: {same} (to 12 digits); give each value once")
        seen[key] = v


def _check_parameters(params: Mapping[str, float]) -> None:
    if params["xi"] < 0:
        raise GearpipeError(f"xi must be ≥ 0, got {params['xi']}")
    if params["eta"] <= 0:
        raise GearpipeError(f"eta must be > 0, got {params['eta']}")
    coast = coast_parameters(params)
    coast_terms = {**{k: v for k, v in params.items() if not k.startswith(COAST)}, **coast}
    for prefix, (_, name) in HARMONIC_FAMILIES.items():
        if prefix == "ea":
            continue
        total = sum(abs(v) for k, v in params.items() if k.startswith(prefix + "_"))
        if total >= 1:
            raise GearpipeError(f"the {prefix}_j amplitudes add up to {total:g} ≥ 1, so {name}~ would reach 0")
        if not coast:
            continue
        mean_key = {"lpa": "lpm", "lga": "lgm", "ka": "km"}[prefix]
        mean = coast.get(mean_key, 1.0)
        total = sum(abs(v) for k, v in coast_terms.items() if k.startswith(prefix + "_"))
        if total >= mean:
            raise GearpipeError(
                f"the coast-flank {prefix}_j amplitudes add up to {total:g} ≥ their mean "
                f"{mean:g} ({mean_key}), so the coast {name}~ would reach 0",
            )


def _with_context(source: str, where: str, build):
    try:
        return build()
    except GearpipeError as exc:
        raise _fail(source, where, str(exc)) from None
    except TypeError as exc:
        raise _fail(source, where, f"unexpected setting ({exc})") from None


def _options(cls, base: Mapping, own: Mapping, where: str, base_where: str, source: str):
    """``cls`` of the top-level settings ``base`` with a study's ``own`` over them; an error is
    reported at the key that causes it: the top-level one when the study sets none of the keys
    and the top-level settings alone fail the same way, else the study's."""
    try:
        return cls(**{**base, **own})
    except (GearpipeError, TypeError) as exc:
        error = exc
    if not own:
        try:
            cls(**base)
        except (GearpipeError, TypeError):
            where = base_where
    if isinstance(error, TypeError):
        raise _fail(source, where, f"unexpected setting ({error})") from None
    raise _fail(source, where, str(error)) from None


@lru_cache(maxsize=1)
def _schema() -> dict:
    """The config's JSON schema as read once per process (read only: it is shared)."""
    return read_yaml(SCHEMA_PATH)


def check_schema(config: Mapping, source: str = "config") -> None:
    """Check ``config`` against the JSON schema; raise a one-line error naming the key."""
    _check_against(_schema(), config, source, ())


def check_fragment(data, fragment: str, source: str, prefix: tuple = (), keys: tuple | None = None) -> None:
    """Check ``data`` against the schema's ``$defs`` entry ``fragment`` (``gear_pair``,
    ``tca_gear_pair``), as the config's own entries of that kind are checked, and that its
    numbers are finite; a one-line error names ``source``, the key (after ``prefix``), the value
    and what is allowed. So a gear pair given as JSON or a file obeys the config's rules. With
    ``keys``, only the rules of those keys of the fragment."""
    schema = _schema()
    if keys is None:
        checked = {"$ref": f"#/$defs/{fragment}", "$defs": schema["$defs"]}
    else:  # only the rules of these keys
        rules = schema["$defs"][fragment]["properties"]
        checked = {"type": "object", "properties": {k: rules[k] for k in keys}, "$defs": schema["$defs"]}
    hit = non_finite(data)
    if hit:
        where = ".".join([*map(str, prefix), hit[0]] if hit[0] else map(str, prefix))
        raise _fail(source, where, f"must be a finite number, got {hit[1]}")
    _check_against(checked, data, source, prefix)


def _check_against(schema: Mapping, config, source: str, prefix: tuple) -> None:
    import jsonschema

    errors = _reported_errors(list(jsonschema.Draft202012Validator(schema).iter_errors(config)))
    if errors:
        e = errors[0]
        where = ".".join(str(p) for p in (*prefix, *e.absolute_path))
        message = e.message
        if "propertyNames" in e.relative_schema_path and e.validator_value == NAME_PATTERN:
            message = f"{e.instance!r} is not a valid name: {NAME_RULE}"
        elif "propertyNames" in e.relative_schema_path:
            message = f"unknown key {e.instance!r}"
        elif e.validator == "additionalProperties" and e.validator_value is False:
            unknown = sorted(set(e.instance) - set(e.schema.get("properties", {})))
            message = f"unknown key {unknown[0]!r}" + (
                f" (allowed: {', '.join(e.schema['properties'])})" if e.schema.get("properties") else ""
            )
        elif e.validator == "unevaluatedProperties":
            message = f"unknown key {_unevaluated_key(e.message)!r}"
        raise _fail(source, where, message)


#: The pattern of the names the config gives (studies, details, load cases, gear pairs): they
#: become file names and Snakemake wildcards.
NAME_PATTERN = "^[A-Za-z][A-Za-z0-9_]*$"
NAME_RULE = "a name starts with a letter and holds only letters, digits and _ (no spaces, dots or dashes)"


def _reported_errors(errors: list) -> list:
    """The schema errors in the order they are reported: by path, leaving out an
    ``unevaluatedProperties`` error where another error lies at or below its place.

    A key that only a branch of ``if``/``then`` declares (the keys of one gear-pair ``type``) is
    "unevaluated" whenever that branch fails, so the failing constraint itself (a value out of
    range, a wrong ``type``, a short list) is what to report, not "unknown key"."""
    others = [list(e.absolute_path) for e in errors if e.validator != "unevaluatedProperties"]

    def masked(e) -> bool:
        path = list(e.absolute_path)
        return e.validator == "unevaluatedProperties" and any(o[: len(path)] == path for o in others)

    return sorted((e for e in errors if not masked(e)), key=lambda e: list(e.absolute_path))


def _unevaluated_key(message: str) -> str:
    """The first key jsonschema names in an unevaluatedProperties message."""
    import re

    found = re.search(r"'([^']*)'", message)
    return found.group(1) if found else message


def parse_config(config: Mapping, source: str = "config") -> WorkflowConfig:
    """Build the studies and details of a schema-valid ``config``, checking values."""
    from .options import check_job_size  # not from sweep: reading a config need not load numba

    _check_finite(config, source)
    baseline = flatten_coast(config["baseline"])
    base_grid = dict(config.get("grid", {}))
    base_solver = dict(config.get("solver", {}))
    continuation = _with_context(source, "continuation", lambda: ContinuationOptions(**config.get("continuation", {})))
    # Only what the run plans is checked: with run_studies, the other studies and their details
    # (a default config's, merged in by --configfile) may not fit a grid or solver changed here.
    run = config.get("run_studies")
    for name in run or ():
        if name not in config["studies"]:
            raise _fail(source, "run_studies", f"no study {name!r} (studies: {', '.join(config['studies'])})")
    planned = {name: config["studies"][name] for name in run} if run else config["studies"]
    studies = {}
    for sname, s in planned.items():
        where = f"studies.{sname}"
        grid = _options(FrequencyGrid, base_grid, s.get("grid", {}), f"{where}.grid", "grid", source)
        solver = _options(SolverOptions, base_solver, s.get("solver", {}), f"{where}.solver", "solver", source)
        _with_context(source, where, lambda: check_job_size(grid, solver))
        names = tuple(s["vary"])
        model = s.get("model", "harmonic")
        for key, values in s["vary"].items():
            check_distinct(values, f"{where}.vary.{key}", source, "in case names")
        _check_vary(s["vary"], model, _load_case_names(config.get("exact", {})), where, source)
        if model == "exact" and "tie" in s:
            raise _fail(
                source,
                f"{where}.tie",
                "exact-model studies take their mesh parameters from the contact tables: nothing to tie",
            )
        cases = []
        for values in itertools.product(*(s["vary"][n] for n in names)):
            varied = {n: v if isinstance(v, str) else float(v) for n, v in zip(names, values)}
            if model == "exact":
                name = case_name(varied)
                n = mesh_harmonics(varied.get("mesh", "exact"))
                if n is not None:
                    _with_context(
                        source,
                        f"{where}.vary.mesh",
                        lambda: check_harmonic_order(varied["mesh"], n, solver.steps_per_period),
                    )
                _with_context(
                    source,
                    f"{where} case {name}",
                    lambda: check_job_size(grid, solver, rate=rate_bound(varied, model)),
                )
                cases.append(CaseSpec(sname, name, dict(varied), varied, grid, solver, model, continuation))
                continue
            params = {**baseline, **varied}
            ties = s.get("tie", {})
            for target, src in ties.items():
                if target in varied:
                    raise _fail(
                        source,
                        f"{where}.tie.{target}",
                        f"{target} is varied (vary.{target}); tying it to {src} would discard its values: "
                        "vary it or tie it, not both",
                    )
                if target == src or src in ties:
                    raise _fail(
                        source,
                        f"{where}.tie.{target}",
                        f"ties to {src!r}, which is "
                        + ("itself" if target == src else "tied in turn")
                        + "; tie to a parameter that is not tied",
                    )
                if src not in params:
                    raise _fail(source, f"{where}.tie.{target}", f"ties to {src!r}, which the case does not have")
                params[target] = params[src]
            name = case_name(varied)
            _with_context(
                source, f"{where} case {name}", lambda: check_case_parameters(params, model, solver.steps_per_period)
            )
            _with_context(
                source, f"{where} case {name}", lambda: check_job_size(grid, solver, rate=rate_bound(params, model))
            )
            cases.append(CaseSpec(sname, name, params, varied, grid, solver, model, continuation))
        if len({c.name for c in cases}) != len(cases):  # values distinct, names not: a safety net
            raise _fail(source, f"{where}.vary", "lists a value twice")
        resolved = {}
        for c in cases:  # two names of one case (mesh harmonic_1 and harmonic_01): one sweep twice
            key = json.dumps(resolved_parameters(c.parameters), sort_keys=True)
            if key in resolved:
                raise _fail(
                    source,
                    f"{where}.vary",
                    f"cases {resolved[key]} and {c.name} are one case (the same parameters once resolved); "
                    "give each case once",
                )
            resolved[key] = c.name
        studies[sname] = Study(
            sname, s.get("title", sname.replace("_", " ")), names, tuple(cases), bool(s.get("continuation", False))
        )
    details = {}
    for dname, d in config.get("details", {}).items():
        where = f"details.{dname}"
        if d["study"] not in config["studies"]:
            raise _fail(source, f"{where}.study", f"no study {d['study']!r}")
        if d["study"] not in studies:  # of a study run_studies leaves out
            continue
        study = studies[d["study"]]
        _with_context(
            source,
            where,
            lambda: check_job_size(
                study.cases[0].grid,
                study.cases[0].solver,
                len(d["omega"]),
                rate=max(rate_bound(c.parameters, c.model) for c in study.cases),
            ),
        )
        wanted = d.get("case", {})
        for k, v in wanted.items():
            given = {type(c.parameters[k]) for c in study.cases if k in c.parameters}
            if not given:
                raise _fail(
                    source,
                    f"{where}.case.{k}",
                    f"no parameter {k!r} in the cases of study {study.name} (it varies {', '.join(study.varied)})",
                )
            if isinstance(v, str) != (str in given):
                kind = "a name" if str in given else "a number"
                raise _fail(source, f"{where}.case.{k}", f"{v!r} ({type(v).__name__}) should be {kind}")
        match = [c for c in study.cases if all(_same(c.parameters.get(k), v) for k, v in wanted.items())]
        if "case" in d and len(match) != 1:
            options = "; ".join(
                f"{k} takes " + ", ".join(dict.fromkeys(_value_text(c.parameters[k]) for c in study.cases))
                for k in wanted
            )
            raise _fail(
                source, f"{where}.case", f"matches {len(match)} cases of study {study.name}, not one ({options})"
            )
        check_distinct(d["omega"], f"{where}.omega", source, "as detail frequencies")
        direction = d.get("direction", "up")
        grid = study.cases[0].grid.values()
        omegas = []
        for w in d["omega"]:
            nearest = float(grid[abs(grid - w).argmin()])
            why = study.cases[0].grid.off_grid(w)
            if why:
                raise _fail(source, f"{where}.omega", why.replace("the frequency grid", "the study's frequency grid"))
            omegas.append(nearest)
        for c in match:
            name = dname if "case" in d else f"{dname}-{c.name}"
            details[name] = DetailSpec(name, c, direction, tuple(omegas), dname)
    exact = config.get("exact")
    pair = _with_context(source, "exact.gear_pair", lambda: GearPair.from_config(exact["gear_pair"])) if exact else None
    gear_pairs, tca_load_cases = _tca_section(exact or {}, source)
    names = _load_case_names(exact or {})
    for name in sorted(names):
        if name.endswith(GROUPS_SUFFIX) and name[: -len(GROUPS_SUFFIX)] in names:
            kind = "tca_load_cases" if name in (exact.get("tca_load_cases") or {}) else "load_cases"
            raise _fail(
                source,
                f"exact.{kind}.{name}",
                f"the name of the groups table of load case {name[: -len(GROUPS_SUFFIX)]} "
                f"(results/exact/condensed/{name}.parquet): choose another name",
            )
    cases = exact.get("load_cases", {}) if exact else {}
    drive = {k: v["drive"] if isinstance(v, Mapping) else v for k, v in cases.items()}
    coast = {k: v["coast"] for k, v in cases.items() if isinstance(v, Mapping) and "coast" in v}
    return WorkflowConfig(studies, details, pair, drive, coast, gear_pairs, tca_load_cases)


def check_inputs(wf: WorkflowConfig, source: str = "config") -> None:
    """Raise naming the key if an input file the config names is missing (relative paths from
    the working directory). The workflow checks this up front: a job whose output exists is
    never rerun, so a vanished input would otherwise keep its stale results."""
    from .tca.contact import check_contact_header, check_load_case_tables

    tables = [
        (f"exact.load_cases.{name}" + (".drive" if name in wf.coast_tables else ""), path)
        for name, path in wf.load_cases.items()
    ] + [(f"exact.load_cases.{name}.coast", path) for name, path in wf.coast_tables.items()]
    for where, path in tables:
        if not Path(path).is_file():
            raise _fail(source, where, f"no such file {path}")
        _with_context(source, where, lambda: check_contact_header(path))  # a contact table, by its header
    for name, path in wf.load_cases.items():  # which flank and torque, as gearpipe condense [--coast] checks
        coast = wf.coast_tables.get(name)
        _with_context(source, f"exact.load_cases.{name}", lambda: check_load_case_tables(path, coast))


def _load_case_names(exact: Mapping) -> set[str]:
    """Names of the load cases of both kinds: tables of one's own TCA program and gearpipe's TCA."""
    return set(exact.get("load_cases", {})) | set(exact.get("tca_load_cases", {}))


def _tca_section(exact: Mapping, source: str) -> tuple[dict[str, TcaGearPair], dict[str, TcaLoadCase]]:
    """Gear pairs declared by geometry and their load cases, checked (geometry included)."""
    from .tca.pairs import TcaGearPair, TcaLoadCase

    if exact and not exact.get("load_cases") and not exact.get("tca_load_cases"):
        raise _fail(source, "exact", "give load_cases (contact tables) or tca_load_cases (gear pairs by geometry)")
    pairs = {
        name: _with_context(source, "", lambda: TcaGearPair.from_mapping(entry, f"exact.gear_pairs.{name}"))
        for name, entry in exact.get("gear_pairs", {}).items()
    }
    cases = {}
    for name, c in exact.get("tca_load_cases", {}).items():
        where = f"exact.tca_load_cases.{name}"
        if name in exact.get("load_cases", {}):
            raise _fail(source, where, "also a name under exact.load_cases; load-case names must be unique")
        if c["gear_pair"] not in pairs:
            raise _fail(source, f"{where}.gear_pair", f"no gear pair {c['gear_pair']!r} under exact.gear_pairs")
        if not c["pinion_torque"] > 0:
            raise _fail(source, f"{where}.pinion_torque", f"{c['pinion_torque']:g} N m is not positive")
        cases[name] = TcaLoadCase(name, c["gear_pair"], float(c["pinion_torque"]), bool(c.get("coast", True)))
        _with_context(source, where, lambda: pairs[c["gear_pair"]].check_load(float(c["pinion_torque"])))
    return pairs, cases


def load_config(path: str | Path) -> WorkflowConfig:
    """Read, schema-check and parse a config file."""
    path = Path(path)
    config = read_yaml(path)
    if not isinstance(config, dict):
        raise GearpipeError(f"{path}: expected a mapping of settings")
    check_schema(config, str(path))
    return parse_config(config, str(path))
