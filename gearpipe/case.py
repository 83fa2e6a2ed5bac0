"""One case of a study, ready to compute: :class:`Case`.

A :class:`~gearpipe.config.CaseSpec` says what a case is (its parameters, grid and solver
settings); a :class:`Case` is built from it (and, for an exact-model case, from the condensed
table of its load case) and holds what every stage needs: the mesh model, the Eq. (6) groups,
the physical scales of an exact-model case, the parameters its tables carry as columns, and
one :class:`~gearpipe.integrate.Discretisation` (the coefficient tables, built once per case and
shared by the sweeps, the shooting, the continuation and the details). Its methods are the
stages of the workflow, each returning a result object whose ``to_pandas()`` is the table::

    case = Case.from_spec(spec, condensed)       # condensed: None for a harmonic case
    response = case.frequency_response()         # sweep and Poincaré tables
    branches = case.continuation(sweep, poincare)
    details = case.details(poincare, "up", [0.7])
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import TYPE_CHECKING

import numpy as np

from .config import CaseSpec, check_case_parameters, harmonic_mesh, mesh_harmonics
from .eom import GearPairParameters
from .errors import GearpipeError
from .integrate import Discretisation
from .mesh import InterpolatedMeshModel, MeshModel, TwoFlankMesh

if TYPE_CHECKING:
    import pandas as pd

#: Columns of a condensed table (``gearpipe condense``) that make the exact mesh model: the mesh
#: phase and λp~, λg~, k~, e~ at it; the coast flank's carry the prefix ``coast_``.
CONDENSED_COLUMNS = ("theta", "lambda_p_t", "lambda_g_t", "k_t", "e_t")


def mesh_from_condensed(condensed: pd.DataFrame, mesh: str = "exact") -> MeshModel:
    """The mesh model of a condensed table: its periodic spline (``mesh="exact"``) or the first
    N harmonics of it (``harmonic_N``); two flanks when the table has the coast flank's columns."""
    theta, *columns = CONDENSED_COLUMNS
    n = mesh_harmonics(mesh)

    def flank(prefix: str, keep_means: bool) -> MeshModel:
        exact = InterpolatedMeshModel(condensed[theta].to_numpy(), *(condensed[prefix + c].to_numpy() for c in columns))
        return exact if n is None else exact.harmonics(n, keep_means=keep_means)

    drive = flank("", False)
    if "coast_k_t" not in condensed:
        return drive
    return TwoFlankMesh(drive, flank("coast_", True))


@dataclass(frozen=True)
class PhysicalScales:
    """What turns an exact-model case's dimensionless results into physical units.

    Attributes
    ----------
    groups : MeshGroups
        The load case's mean mesh values and Eq. (6) groups (:class:`gearpipe.tca.condense.MeshGroups`).
    pinion_teeth : int
        N_p: the mesh frequency over the pinion's rotation frequency.
    """

    groups: object
    pinion_teeth: int

    def add_frequency_columns(self, table):
        """``table`` (a DataFrame or a dict of columns) with ``mesh_frequency_hz`` (ω~ ωn / 2π)
        and ``pinion_speed_rpm`` (× 60 / N_p) of its ``omega``, added in place."""
        table["mesh_frequency_hz"] = table["omega"] * self.groups.omega_n / (2 * np.pi)
        table["pinion_speed_rpm"] = table["mesh_frequency_hz"] * 60 / self.pinion_teeth
        return table


@dataclass(frozen=True)
class Case:
    """A case ready to compute (see the module docstring).

    Attributes
    ----------
    spec : CaseSpec
    mesh : MeshModel
    pair : GearPairParameters
        The Eq. (6) groups: the case's own, or for an exact-model case its load case's with
        ξ = ζ/(1+η) of the case's damping ratio ζ.
    parameters : dict
        The parameters the case's tables carry as columns.
    scales : PhysicalScales or None
        Physical units of an exact-model case (None for a harmonic one).
    """

    spec: CaseSpec
    mesh: MeshModel
    pair: GearPairParameters
    parameters: dict
    scales: PhysicalScales | None = None

    @classmethod
    def from_spec(cls, spec: CaseSpec, condensed: pd.DataFrame | None = None) -> Case:
        """The case of ``spec``; an exact-model case needs the ``condensed`` table of its load
        case (as :func:`gearpipe.tables.read_table` returns it, with its metadata). The spec is
        checked as the config checks its cases (:func:`gearpipe.config.check_case_parameters`,
        :func:`gearpipe.options.check_job_size`), so a hand-written ``--spec`` is too."""
        from .options import check_job_size

        try:
            check_case_parameters(spec.parameters, spec.model, spec.solver.steps_per_period)
            check_job_size(spec.grid, spec.solver)
        except GearpipeError as exc:
            raise GearpipeError(f"case {spec.study}/{spec.name}: {exc}") from None
        if spec.model == "harmonic":
            case = cls(spec, harmonic_mesh(spec.parameters), spec.pair(), dict(spec.parameters))
            return case._checked_size()
        if condensed is None:
            raise GearpipeError(f"case {spec.study}/{spec.name} uses the exact mesh model: give --condensed TABLE")
        from .tca.condense import MeshGroups

        exact = condensed.attrs["gearpipe"]["parameters"]
        groups = exact["groups"]
        pair = spec.pair(groups)
        params = {
            **spec.parameters,
            "damping_ratio": spec.damping_ratio(groups),
            "Tp": pair.Tp,
            "xi": pair.xi,
            "eta": pair.eta,
            "pinion_torque": groups["pinion_torque"],
            "omega_n": groups["omega_n"],
        }
        scales = PhysicalScales(MeshGroups(**groups), int(exact["gear_pair"]["pinion_teeth"]))
        mesh = mesh_from_condensed(condensed, spec.parameters.get("mesh", "exact"))
        return cls(spec, mesh, pair, params, scales)._checked_size()

    def _checked_size(self) -> Case:
        """The case, once its sweep is checked to fit with the steps per period its damping and
        stiffness ask for (:func:`gearpipe.options.check_job_size` with the discretisation's rate)."""
        from .options import check_job_size

        try:
            check_job_size(self.spec.grid, self.spec.solver, rate=self.discretisation.rate)
        except GearpipeError as exc:
            raise GearpipeError(f"case {self.spec.study}/{self.spec.name}: {exc}") from None
        return self

    @classmethod
    def from_config(cls, config, study: str, name: str, root=".") -> Case:
        """The case ``name`` of ``study`` in a :class:`~gearpipe.config.WorkflowConfig`; an
        exact-model case condenses its load case's contact tables (``exact.load_cases``,
        relative to ``root``, or gearpipe's TCA of ``exact.tca_load_cases``) in memory, as
        ``gearpipe condense`` does (:func:`condensed_load_case`)."""
        spec = config.case(study, name)
        if spec.model == "harmonic":
            return cls.from_spec(spec)
        return cls.from_spec(spec, condensed_load_case(config, spec.parameters["load_case"], root))

    @property
    def label(self) -> str:
        """``study/case``, for messages."""
        return f"{self.spec.study}/{self.spec.name}"

    @property
    def metadata(self) -> dict:
        """The parameters the case's tables record in their metadata: the spec, and the load
        case's groups for an exact-model case."""
        s = self.spec
        meta = {
            "study": s.study,
            "case": s.name,
            "model": s.model,
            "parameters": s.parameters,
            "varied": s.varied,
            "grid": vars(s.grid),
            "solver": vars(s.solver),
        }
        return meta if self.scales is None else {**meta, "groups": self.scales.groups.to_dict()}

    @cached_property
    def discretisation(self) -> Discretisation:
        """Steps per period and coefficient tables of the case (built once, on first use)."""
        return Discretisation(self.mesh, self.pair, self.spec.solver.steps_per_period)

    def frequency_response(self, policy: str | None = None):
        """Increasing, decreasing and LTV sweeps over the case's grid (:class:`gearpipe.sweep.FrequencyResponse`).

        ``policy`` (:func:`gearpipe.status.enforce`): ``raise`` makes a diverged sweep an error
        naming the case and frequency, ``return`` returns it with its status; by default the
        one ``solver.on_divergence`` asks for.
        """
        from .sweep import frequency_response

        response = frequency_response(
            self.mesh,
            self.pair,
            self.spec.grid,
            self.spec.solver,
            self.parameters,
            discretisation=self.discretisation,
            scales=self.scales,
        )
        response.check(policy or self.spec.solver.policy, self.label, self.spec.solver)
        return response

    def continuation(self, sweep: pd.DataFrame, poincare: pd.DataFrame):
        """Periodic branches of the case (:class:`gearpipe.continuation.ContinuationResult`),
        from the first period-one state of its increasing sweep (``sweep`` and ``poincare``:
        its tables); no branch when the sweep has none."""
        from .continuation import continuation_start, continue_case

        start = continuation_start(sweep, poincare)
        if start is None:
            from .continuation import ContinuationResult

            return ContinuationResult([])
        omega, state = start
        grid = self.spec.grid.values()
        return continue_case(
            self.mesh,
            self.pair,
            omega,
            state,
            (grid[0], grid[-1]),
            self.spec.continuation,
            self.spec.solver,
            discretisation=self.discretisation,
        )

    def details(self, poincare: pd.DataFrame, direction: str, omegas, source: str = "Poincaré table", sweep=None):
        """Steady-state details at ``omegas`` of the ``direction`` sweep, each from the first
        Poincaré point that sweep recorded there (:class:`gearpipe.steady_state.SteadyStateDetails`);
        with the case's ``sweep`` table, each says whether it agrees with the sweep's class
        there (:func:`gearpipe.steady_state.sweep_agreement`)."""
        import dataclasses

        from .steady_state import (
            SteadyStateDetails,
            poincare_start,
            rows_at,
            steady_state_detail,
            sweep_agreement,
        )

        details = []
        for w in omegas:
            d = steady_state_detail(
                self.mesh,
                self.pair,
                w,
                poincare_start(poincare, w, direction, source),
                self.spec.solver,
                nonlinear=direction != "ltv",
                direction=direction,
                discretisation=self.discretisation,
            )
            if sweep is not None:
                rows, points = rows_at(sweep, w, direction), rows_at(poincare, w, direction).sort_values("point")
                if not rows.empty:
                    agreement = sweep_agreement(d, rows.iloc[0], points[["p", "dp"]].to_numpy(float), self.spec.solver)
                    d = dataclasses.replace(d, sweep=agreement)
            details.append(d)
        return SteadyStateDetails(
            tuple(details), self.mesh, self.pair, None if self.scales is None else self.scales.groups
        )


def condense_tables(
    cells: pd.DataFrame,
    pair,
    coast: pd.DataFrame | None = None,
    *,
    load_case: str,
    source: str = "contact table",
    coast_source: str | None = None,
):
    """The condensed table of a load case's contact ``cells`` (and ``coast`` cells, the coast
    flank's), its :class:`~gearpipe.tca.condense.MeshGroups` and the table's metadata (source,
    load case, gear pair, groups: what :meth:`Case.from_spec` reads), as ``gearpipe condense``
    writes them."""
    from dataclasses import asdict

    from .tca.condense import condense, mesh_groups, with_coast
    from .tca.contact import check_flank_tables

    if coast is not None:
        check_flank_tables(cells, coast, source, coast_source or "coast table")
    condensed = condense(cells, pair, source=source)
    groups = mesh_groups(condensed, pair, float(cells["pinion_torque"].iloc[0]))
    if coast is not None:  # the coast flank's columns, scaled by the drive flank's means
        condensed = with_coast(condensed, coast, pair, source=coast_source or "coast table")
    meta = {
        "source": source,
        "load_case": load_case,
        "gear_pair": asdict(pair),
        "groups": groups.to_dict(),
        **({"coast_source": coast_source} if coast is not None else {}),
    }
    return condensed, groups, meta


def condensed_load_case(config, load_case: str, root=".") -> pd.DataFrame:
    """The condensed table of a load case of ``config``, with the metadata :meth:`Case.from_spec`
    reads, as ``gearpipe condense`` writes it (:func:`condense_tables`): from its contact tables
    (``exact.load_cases``, paths relative to ``root``), or for a load case of gearpipe's TCA
    (``exact.tca_load_cases``) from the TCA of its gear pair run in memory (drive flank, and
    coast unless ``coast: false``)."""
    from pathlib import Path

    from .tca.contact import read_contact_table

    pair = config.contact_pair(load_case)  # raises naming the load case if there is none
    tca_case = config.tca_load_cases.get(load_case)
    source = "contact table"
    if tca_case is not None:  # gearpipe's TCA, written and read back as the tca and condense rules do
        import tempfile

        gear_pair = config.gear_pairs[tca_case.gear_pair]
        with tempfile.TemporaryDirectory() as tmp:
            tables = {}
            for flank in ("drive", "coast") if tca_case.coast else ("drive",):
                path = Path(tmp) / f"{flank}.parquet"
                gear_pair.run(tca_case.pinion_torque, flank, out=path)
                tables[flank] = read_contact_table(path, pair, flank=flank)
        cells, coast = tables["drive"], tables.get("coast")
    else:
        path = Path(root) / config.load_cases[load_case]
        cells, source = read_contact_table(path, pair, flank="drive"), str(path)
        coast = None
        if load_case in config.coast_tables:
            coast = read_contact_table(Path(root) / config.coast_tables[load_case], pair, flank="coast")
    condensed, _, meta = condense_tables(cells, pair, coast, load_case=load_case, source=source)
    condensed.attrs["gearpipe"] = {"parameters": meta}  # as read_table gives it
    return condensed
