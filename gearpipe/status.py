"""One status vocabulary for every result: sweep rows, sweeps, periodic orbits and branches.

:class:`Status` is a string enumeration (its values are what the tables hold, so a table
reads ``ok`` or ``unbounded``, not a number) with a one-line message per member. The compiled
kernels return the small integer codes :data:`KERNEL_OK` and :data:`KERNEL_DIVERGED`
(numba returns no Python enumerations); :meth:`Status.from_kernel` turns them into members.
Raising is a choice of the caller, by an explicit policy (:func:`enforce`), not a side effect
of computing: a result always carries its status, and ``policy="raise"`` turns a failure into
one :class:`StatusError` naming where it happened.
"""

from __future__ import annotations

from enum import StrEnum

from .errors import GearpipeError

#: Codes the compiled kernels return.
KERNEL_OK, KERNEL_DIVERGED = 0, 1


class Status(StrEnum):
    """How a computation ended; the value is the text written to tables."""

    #: Sweep row or whole sweep: the response stayed bounded.
    OK = "ok"
    #: Sweep row: the response diverged there (|p~| passed the limit or kept growing); branch
    #: end: the orbit's amplitude passed ``continuation.max_amplitude``.
    UNBOUNDED = "unbounded"
    #: Integration, sweep, orbit or branch start: |p~| or |p~'| passed the divergence limit.
    DIVERGED = "diverged"
    #: Shooting: Newton converged.
    CONVERGED = "converged"
    #: Shooting: Newton took its iterations without converging.
    NOT_CONVERGED = "not-converged"
    #: Shooting: M − I is singular (a multiplier exactly 1, at a fold).
    SINGULAR = "singular"
    #: Branch end: the branch reached an end of the frequency grid.
    GRID_END = "grid-end"
    #: Branch end: the branch closed on itself.
    CLOSED = "closed"
    #: Branch end: a period-doubled branch merged back into its parent.
    MERGED = "merged"
    #: Branch end: the corrector failed down to the smallest step.
    STEP_TOO_SMALL = "step-too-small"
    #: Branch end: the branch reached ``max_points``.
    MAX_POINTS = "max-points"
    #: Branch start: a branch switched onto at a period doubling.
    PERIOD_DOUBLING = "period-doubling"

    @property
    def message(self) -> str:
        """One line saying what the status means."""
        return _MESSAGES[self.name]

    @property
    def failed(self) -> bool:
        """True for a status that :func:`enforce` with ``policy="raise"`` raises on."""
        return self.name in _FAILURES

    @classmethod
    def from_kernel(cls, code: int) -> Status:
        """The status of a kernel's return code."""
        return cls.OK if code == KERNEL_OK else cls.DIVERGED


_MESSAGES = {
    "OK": "the response stayed bounded",
    "UNBOUNDED": "unbounded (the response passed solver.divergence_limit or kept growing; a branch's amplitude "
    "passed continuation.max_amplitude)",
    "DIVERGED": "the response diverged (|p~| or |p~'| passed solver.divergence_limit, or kept growing)",
    "CONVERGED": "Newton converged",
    "NOT_CONVERGED": "Newton did not converge in solver.newton_max_iterations iterations",
    "SINGULAR": "M − I is singular (a Floquet multiplier exactly 1: a fold)",
    "GRID_END": "the branch reached an end of the frequency grid",
    "CLOSED": "the branch closed on itself",
    "MERGED": "the period-doubled branch merged back into its parent branch",
    "STEP_TOO_SMALL": "the corrector failed down to continuation.ds_min",
    "MAX_POINTS": "the branch reached continuation.max_points",
    "PERIOD_DOUBLING": "the branch was switched onto at a period doubling",
}
_FAILURES = {"UNBOUNDED", "DIVERGED", "NOT_CONVERGED", "SINGULAR"}

#: Policies of :func:`enforce`.
POLICIES = ("raise", "return")


class StatusError(GearpipeError):
    """A failed status under ``policy="raise"``; ``status`` says which."""

    def __init__(self, message: str, status: Status):
        super().__init__(message)
        self.status = status


def check_policy(policy: str) -> str:
    """``policy`` if it is one of :data:`POLICIES`, else a one-line error."""
    if policy not in POLICIES:
        raise GearpipeError(f"status policy must be one of {', '.join(POLICIES)}, got {policy!r}")
    return policy


def enforce(status: Status, policy: str, where: str, detail: str = "") -> Status:
    """Return ``status``; with ``policy="raise"`` raise :class:`StatusError` if it failed.

    The error reads ``{where}: {detail}``, by default ``{where}: {status.message}``.
    """
    check_policy(policy)
    if policy == "raise" and status.failed:
        raise StatusError(f"{where}: {detail or status.message}", status)
    return status
