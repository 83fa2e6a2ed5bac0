"""Bevel and hypoid pairs: the crossed-axis cell positions and normals, with the compliance,
separations and load distribution of the virtual cylindrical gear pair (ISO 10300).

The virtual pair (helical, in the mean section) gives the plane-of-action coordinates of the
cells, their initial separations (ease-off as flank modifications), their compliance (§2 of
docs/tca.md) and the contact problem. The cells are then placed around the mean point of the
real pair with the 3-D axes, each with a conjugate normal (perpendicular to the relative
velocity), so λp and λg are the directional rotation radii of the crossed axes, and the
torque balance uses them. docs/tca.md §6.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import GearpipeError
from .checks import check_fields, check_point, check_teeth
from .compliance import ComplianceOptions
from .contact import Axis, GearPair
from .cutting import unit
from .geometry import FlankModifications, GearPairGeometry
from .load_distribution import (
    LoadCase,
    LoadedContact,
    Placement,
    SolverOptions,
    loaded_contact,
)


def _crossing_points(a: Axis, b: Axis):
    """Closest points of two skew axes (on a, on b); for intersecting axes the same point."""
    pa, da = np.asarray(a.point, float), np.asarray(a.direction, float)
    pb, db = np.asarray(b.point, float), np.asarray(b.direction, float)
    w = pa - pb
    cross = np.cross(da, db)
    if np.linalg.norm(cross) < 1e-12:
        raise GearpipeError("gear_axis: parallel to the pinion axis (use GearPairGeometry for a cylindrical pair)")
    A, B, C = da @ da, da @ db, db @ db
    D, E = da @ w, db @ w
    den = A * C - B * B
    t, s = (B * E - C * D) / den, (A * E - B * D) / den
    return pa + t * da, pb + s * db


#: Smallest distance [m] of the mean point from either axis (its mean radius).
MIN_MEAN_RADIUS = 1e-6
#: What a key of the virtual cylindrical pair comes from, on the hypoid pair (docs/tca.md §6):
#: its tooth numbers from the teeth and the mean point, helix angle from the spiral angles, pressure
#: angle from the flank's, tip radii from the shifts and addendum.
VIRTUAL_KEYS = {
    "pinion_teeth": "pinion_teeth",
    "gear_teeth": "gear_teeth",
    "normal_module": "mean_point",
    "normal_pressure_angle": "{flank}_pressure_angle",
    "helix_angle": "pinion_spiral_angle",
    "pinion_tip_radius": "pinion_shift",
    "gear_tip_radius": "gear_shift",
    "centre_distance": "mean_point",
}


#: Largest offset of a hypoid pair over the gear's mean radius (design practice keeps it under a
#: quarter of the gear's outer diameter; beyond, the virtual pair is no longer a gear pair).
MAX_OFFSET_RATIO = 0.5


@dataclass(frozen=True)
class HypoidGeometry:
    """A bevel or hypoid pair by its axes, mean point and tooth data.

    Attributes
    ----------
    pinion_teeth, gear_teeth : int
    pinion_axis, gear_axis : Axis
        In the frame of the tables; their distance is the offset (0 for a bevel pair).
    mean_point : tuple of 3 floats
        Mean point of the tooth flanks [m] (mid face, on the pitch cones); its distances from
        the axes are the mean pitch radii r_m1, r_m2.
    pinion_spiral_angle : float
        β_m1 [deg] at the mean point; β_m2 follows from the equal mean normal module.
    face_width : float
        b [m].
    drive_pressure_angle, coast_pressure_angle : float
        Normal pressure angles of the two flanks [deg].
    pinion_shift, gear_shift, addendum_factor, dedendum_factor : float
        Of the virtual cylindrical gears (long and short addendum: x2 = −x1).
    """

    pinion_teeth: int
    gear_teeth: int
    pinion_axis: Axis
    gear_axis: Axis
    mean_point: tuple[float, float, float]
    pinion_spiral_angle: float = 50.0
    face_width: float = 0.040
    drive_pressure_angle: float = 20.0
    coast_pressure_angle: float = 20.0
    pinion_shift: float = 0.3
    gear_shift: float = -0.3
    addendum_factor: float = 1.0
    dedendum_factor: float = 1.25

    def __post_init__(self):
        # Types first (whole numbers of teeth, finite numbers), then ranges, then the geometry:
        # each check may rely on the ones before, so the message names the key at fault.
        check_fields(self)
        for name in ("pinion_axis", "gear_axis"):
            if not isinstance(getattr(self, name), Axis):
                raise GearpipeError(f"{name}: expected an axis (point and direction), got {getattr(self, name)!r}")
        point = check_point("mean_point", self.mean_point)
        check_teeth(self, 1)
        if not self.face_width > 0:
            raise GearpipeError(f"face_width: {self.face_width:g} m is not positive")
        if not 0 < self.pinion_spiral_angle < 75:
            raise GearpipeError(f"pinion_spiral_angle: {self.pinion_spiral_angle:g}° outside (0, 75)°")
        for flank in ("drive", "coast"):
            alpha = getattr(self, f"{flank}_pressure_angle")
            if not 5.0 <= alpha <= 45.0:
                raise GearpipeError(f"{flank}_pressure_angle: {alpha:g}° outside 5–45°")
        if np.linalg.norm(np.cross(self._axis(0)[1], self._axis(1)[1])) < 1e-12:
            raise GearpipeError(
                f"gear_axis: direction {list(self.gear_axis.direction)} is parallel to the pinion axis; a bevel "
                "or hypoid pair has crossed axes (a cylindrical pair is type involute)"
            )
        for member, name in enumerate(("pinion", "gear")):
            r = self.mean_radius(member)
            if not r > MIN_MEAN_RADIUS:
                raise GearpipeError(
                    f"mean_point: {list(point)} lies on the {name} axis (mean radius {r:.3g} m); the mean "
                    "point of the flanks must lie off both axes"
                )
        offset, r_gear = self.offset, self.mean_radius(1)
        if offset > MAX_OFFSET_RATIO * r_gear:
            raise GearpipeError(
                f"gear_axis: point {list(self.gear_axis.point)} puts the axes {offset:.4g} m apart, more than "
                f"{MAX_OFFSET_RATIO:g} × the gear's mean radius {r_gear:.4g} m (the distance of mean_point from the "
                "gear axis): the offset of a hypoid pair must be at most that (design practice: a quarter of the "
                "gear's outer diameter)"
            )
        cone = min(self.mean_radius(i) / math.sin(self.pitch_angle(i)) for i in (0, 1))
        if self.face_width >= cone:
            raise GearpipeError(
                f"face_width: {self.face_width:g} m is not below the mean cone distance {cone:.4g} m (the face "
                "would reach past the cone apex); expected a face width below it (commonly under a third)"
            )
        if self.cos_gear_spiral >= 1.0:
            raise GearpipeError(
                f"pinion_spiral_angle: {self.pinion_spiral_angle:g}° leaves no gear spiral angle "
                f"(cos β_m2 = {self.cos_gear_spiral:.4f} ≥ 1); increase it"
            )
        # Eq. (4) takes the gear to turn positively about its axis direction when the pinion
        # does: then both surfaces move the same way at the mean point.
        ap, jp = self._axis(0)
        ag, jg = self._axis(1)
        p = np.asarray(self.mean_point, float)
        if np.cross(jp, p - ap) @ -np.cross(jg, p - ag) <= 0:
            raise GearpipeError(
                "gear_axis: with this direction the gear turns against the pinion at the mean point; "
                "reverse the direction"
            )
        for flank in ("drive", "coast"):
            try:
                self.virtual(flank)  # the virtual pairs check their own geometry
            except GearpipeError as exc:
                if exc.key is None:
                    raise
                raise exc.rekeyed(
                    self.virtual_key(exc.key, flank),
                    f"in the virtual cylindrical pair of the {flank} flank, docs/tca.md §6",
                ) from None

    def mean_point_message(self, flank: str, problem: str) -> str:
        """A one-line error naming ``mean_point`` for a ``problem`` of the virtual pair it gives."""
        radii = ", ".join(f"{self.mean_radius(i):.4g}" for i in (0, 1))
        cones = ", ".join(f"{math.degrees(self.pitch_angle(i)):.4g}" for i in (0, 1))
        return (
            f"mean_point: {list(self.mean_point)} (mean radii {radii} m, pitch cones {cones}° of pinion and gear) "
            f"gives a {flank}-flank virtual cylindrical pair (docs/tca.md §6) that cannot mesh: {problem}; expected "
            "a mean point nearer the crossing of the axes, as in a designed pair (pitch cones adding up to about "
            "the shaft angle)"
        )

    @staticmethod
    def virtual_key(key: str, flank: str) -> str:
        """The key of the hypoid pair behind ``key`` of its virtual cylindrical pair."""
        return VIRTUAL_KEYS.get(key, key).format(flank=flank)

    # ---- the crossed axes --------------------------------------------------------------------
    def _axis(self, member):
        axis = (self.pinion_axis, self.gear_axis)[member]
        return np.asarray(axis.point, float), np.asarray(axis.direction, float)

    def mean_radius(self, member: int) -> float:
        a, j = self._axis(member)
        d = np.asarray(self.mean_point, float) - a
        return float(np.linalg.norm(d - (d @ j) * j))

    @property
    def offset(self) -> float:
        cp, cg = _crossing_points(self.pinion_axis, self.gear_axis)
        return float(np.linalg.norm(cp - cg))

    def pitch_angle(self, member: int) -> float:
        """δ [rad]: half-angle of the pitch cone through the mean point, its apex taken at the
        member's point nearest the mating axis (the axes' crossing point for a bevel pair)."""
        apex = _crossing_points(self.pinion_axis, self.gear_axis)[member]
        return math.asin(self.mean_radius(member) / float(np.linalg.norm(np.asarray(self.mean_point) - apex)))

    @property
    def mean_normal_module(self) -> float:
        """m_mn = 2 r_m1 cos β_m1 / z1 [m]."""
        return 2 * self.mean_radius(0) * math.cos(math.radians(self.pinion_spiral_angle)) / self.pinion_teeth

    @property
    def cos_gear_spiral(self) -> float:
        return self.gear_teeth * self.mean_normal_module / (2 * self.mean_radius(1))

    @property
    def gear_spiral_angle(self) -> float:
        """β_m2 [deg] from the equal mean normal module."""
        return math.degrees(math.acos(self.cos_gear_spiral))

    def virtual(self, flank: str = "drive") -> GearPairGeometry:
        """The virtual cylindrical gear pair of one flank (:func:`virtual_cylindrical_pair`)."""
        return virtual_cylindrical_pair(
            (self.mean_radius(0), self.mean_radius(1)),
            (self.pitch_angle(0), self.pitch_angle(1)),
            (self.pinion_spiral_angle, self.gear_spiral_angle),
            self.mean_normal_module,
            self.drive_pressure_angle if flank == "drive" else self.coast_pressure_angle,
            self.face_width,
            (self.pinion_shift, self.gear_shift),
            self.addendum_factor,
            self.dedendum_factor,
        )

    def mean_frame(self):
        """Pinion pitch-cone frame at the mean point: generatrix e_g (from the apex), pinion
        velocity direction e_t, outward cone normal e_c."""
        a, j = self._axis(0)
        p = np.asarray(self.mean_point, float)
        apex = _crossing_points(self.pinion_axis, self.gear_axis)[0]
        e_g = unit(p - apex)
        e_t = unit(np.cross(j, p - a))
        d = p - a
        radial = unit(d - (d @ j) * j)
        e_c = unit(radial - (radial @ e_g) * e_g)
        return e_g, e_t, e_c

    def sliding(self, r: np.ndarray) -> np.ndarray:
        """Relative velocity of pinion and gear at points ``r`` (pinion at unit speed) [m/rad]."""
        ap, jp = self._axis(0)
        ag, jg = self._axis(1)
        v_p = np.cross(jp, r - ap)
        v_g = -self.pinion_teeth / self.gear_teeth * np.cross(jg, r - ag)
        return v_p - v_g

    def design_normal(self, flank: str) -> np.ndarray:
        """Flank normal at the mean point from spiral and pressure angle, along the load on the
        gear (drive) or on the pinion (coast); of the two spiral hands the conjugate one (the
        one nearer perpendicular to the relative velocity)."""
        e_g, e_t, e_c = self.mean_frame()
        beta = math.radians(self.pinion_spiral_angle)
        alpha = math.radians(self.drive_pressure_angle if flank == "drive" else self.coast_pressure_angle)
        w = self.sliding(np.asarray(self.mean_point, float)[None, :])[0]  # (zero at a bevel pitch point)
        best = None
        for hand in (1.0, -1.0):
            m = -hand * math.sin(beta) * e_g + math.cos(beta) * e_t
            # Drive: the pinion flank facing its motion pushes the gear along m and away from
            # the pinion axis; coast: the load on the pinion's back flank, reversed, is
            # along m and towards the pinion axis.
            n = math.cos(alpha) * m + (1.0 if flank == "drive" else -1.0) * math.sin(alpha) * e_c
            if best is None or abs(n @ w) < abs(best @ w):
                best = n
        return best

    def gear_pair(self, pinion_inertia: float, gear_inertia: float, backlash: float, damping_ratio: float) -> GearPair:
        return GearPair(
            self.pinion_teeth,
            self.gear_teeth,
            pinion_inertia,
            gear_inertia,
            backlash,
            damping_ratio,
            self.pinion_axis,
            self.gear_axis,
        )


def virtual_cylindrical_pair(
    mean_radii,
    pitch_angles,
    spiral_angles,
    normal_module,
    pressure_angle,
    face_width,
    shifts,
    addendum,
    dedendum,
    thickness_modifications=(0.0, 0.0),
) -> GearPairGeometry:
    """The virtual cylindrical gear pair of a bevel or hypoid pair in its mean section (ISO
    10300-1: d_v = d_m / cos δ).

    Helix angle β_v = (β_m1 + β_m2)/2, normal module m_mn, z_v = 2 r_v cos β_v / m_mn (for a
    bevel pair z/cos δ; the hypoid form keeps the mean normal pitch of both members).

    Parameters
    ----------
    mean_radii : (float, float)
        r_m1, r_m2 [m].
    pitch_angles : (float, float)
        δ1, δ2 [rad].
    spiral_angles : (float, float)
        β_m1, β_m2 [deg].
    normal_module, face_width : float
        [m].
    pressure_angle : float
        The flank's normal pressure angle [deg].
    shifts : (float, float)
        Profile shifts x1, x2 of the virtual gears.
    addendum, dedendum : float
        Factors of the basic rack.
    thickness_modifications : (float, float)
        x_sm1, x_sm2 of the virtual gears (:class:`~gearpipe.tca.geometry.GearPairGeometry`).
    """
    beta_v = math.radians(sum(spiral_angles) / 2)
    z_v = [2 * r / math.cos(d) * math.cos(beta_v) / normal_module for r, d in zip(mean_radii, pitch_angles)]
    return GearPairGeometry(
        z_v[0],
        z_v[1],
        normal_module,
        pressure_angle,
        math.degrees(beta_v),
        face_width,
        shifts[0],
        shifts[1],
        addendum,
        dedendum,
        virtual=True,
        pinion_thickness_modification=thickness_modifications[0],
        gear_thickness_modification=thickness_modifications[1],
    )


def conjugate(hyp: HypoidGeometry, n0: np.ndarray, r: np.ndarray) -> np.ndarray:
    """The unit normals nearest ``n0`` perpendicular to the relative velocity at ``r``: the
    condition of conjugate action, which makes λg/λp = N_g/N_p at every cell."""
    w = hyp.sliding(r)
    speed = np.linalg.norm(w, axis=1, keepdims=True)
    # Pure rolling (a bevel pair's pitch line): every normal is conjugate; keep n0 there.
    w = np.where(speed > 1e-9 * hyp.mean_radius(0), w / np.maximum(speed, 1e-300), 0.0)
    return unit(n0[None, :] - (w @ n0)[:, None] * w)


def hypoid_placement(hyp: HypoidGeometry):
    """Placement of the virtual pair's cells on the crossed-axis pair (docs/tca.md §6)."""

    def place(virtual: GearPairGeometry, grid, coast: bool) -> Placement:
        flank = "coast" if coast else "drive"
        p = np.asarray(hyp.mean_point, float)
        n0 = hyp.design_normal(flank)
        n_mean = conjugate(hyp, n0, p[None, :])[0]
        e_g = hyp.mean_frame()[0]
        t0 = unit(e_g - (e_g @ n_mean) * n_mean)  # the virtual axis projected on the flank
        beta_b = virtual.base_helix_angle * (-1.0 if coast else 1.0)
        s_a, s_e = virtual.path_of_contact
        ds, dy = grid.s - (s_a + s_e) / 2, grid.y - virtual.face_width / 2
        along_normal = ds * math.cos(beta_b) + dy * math.sin(beta_b)
        along_line = -ds * math.sin(beta_b) + dy * math.cos(beta_b)
        r = p[None, :] + along_normal[:, None] * n_mean[None, :] + along_line[:, None] * t0[None, :]
        n = conjugate(hyp, n0, r)
        a, j = hyp._axis(0)
        arm = np.einsum("ij,ij->i", n, np.cross(j, r - a))
        nominal = float(n_mean @ np.cross(j, p - a))
        roll = grid.roll_index * (2 * math.pi / hyp.pinion_teeth) / len(grid.roll_angles)
        return Placement(roll, r, n, arm, nominal)

    return place


def hypoid_contact(
    hyp: HypoidGeometry,
    load_case: LoadCase,
    compliance: ComplianceOptions = ComplianceOptions(),
    solver: SolverOptions = SolverOptions(),
) -> LoadedContact:
    """Loaded tooth contact analysis of a bevel or hypoid pair for one load case and flank."""
    return loaded_contact(hyp.virtual(load_case.flank), load_case, compliance, solver, placement=hypoid_placement(hyp))


#: Ease-off of the baseline hypoid pair, as flank modifications of the virtual pair: lengthwise
#: and profile crowning that localise the contact (a design choice of this model, not fitted).
BASELINE_EASE_OFF = FlankModifications(lead_crowning=40e-6, profile_crowning=15e-6)


def baseline_hypoid(pinion_axis: Axis, gear_axis: Axis, mean_point, **changes) -> HypoidGeometry:
    """The baseline automotive hypoid pair (10/43 teeth) on the given axes and mean point."""
    return HypoidGeometry(10, 43, pinion_axis, gear_axis, tuple(float(v) for v in mean_point), **changes)
