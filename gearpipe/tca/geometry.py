"""Involute spur and helical gear pairs: gear data, the path of contact, contact lines in the
plane of action and the initial separations that flank modifications and misalignment give.

Formulas (docs/tca.md §1): transverse quantities from the normal ones (ISO 21771), working
pressure angle from the centre distance, path of contact from the tip radii, undercut and
pointed-tip limits from generation by the basic rack (ISO 53 / ISO 21771).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import GearpipeError
from .checks import check_fields, check_positive, check_teeth


def involute(alpha):
    """inv α = tan α − α."""
    return np.tan(alpha) - alpha


def _inverse_involute(value: float) -> float:
    """α with inv α = ``value`` (Newton from the Cheng approximation; converges in a few steps)."""
    alpha = (3 * value) ** (1 / 3)
    for _ in range(50):
        step = (math.tan(alpha) - alpha - value) / math.tan(alpha) ** 2
        alpha -= step
        if abs(step) < 1e-15:
            break
    return alpha


@dataclass(frozen=True)
class FlankModifications:
    """Flank modifications of one flank of the pair, as material removed normal to the flank [m].

    Tip and root relief are given per member; their ``*_length`` is measured along the path of
    contact (roll length), from the tip (tip relief) or from the start of the active profile
    (root relief). ``*_shape`` is ``"linear"`` or ``"parabolic"``. Profile crowning is the total
    of both members at the ends of the active profile, lead crowning at the ends of the face;
    lead slope (helix deviation) is the difference in separation from one end of the face to
    the other (positive: more separation at the far end, y = b).
    """

    pinion_tip_relief: float = 0.0
    pinion_tip_relief_length: float = 0.0
    gear_tip_relief: float = 0.0
    gear_tip_relief_length: float = 0.0
    pinion_root_relief: float = 0.0
    pinion_root_relief_length: float = 0.0
    gear_root_relief: float = 0.0
    gear_root_relief_length: float = 0.0
    relief_shape: str = "linear"
    profile_crowning: float = 0.0
    lead_crowning: float = 0.0
    lead_slope: float = 0.0

    def __post_init__(self):
        check_fields(self)
        if self.relief_shape not in ("linear", "parabolic"):
            raise GearpipeError(f"relief_shape: {self.relief_shape!r}, expected 'linear' or 'parabolic'")
        for name in (
            "pinion_tip_relief",
            "gear_tip_relief",
            "pinion_root_relief",
            "gear_root_relief",
            "pinion_tip_relief_length",
            "gear_tip_relief_length",
            "pinion_root_relief_length",
            "gear_root_relief_length",
            "profile_crowning",
            "lead_crowning",
        ):
            if getattr(self, name) < 0:
                raise GearpipeError(f"{name}: {getattr(self, name):g} m is negative")
        for member in ("pinion", "gear"):
            for kind in ("tip", "root"):
                amount, length = (
                    getattr(self, f"{member}_{kind}_relief"),
                    getattr(self, f"{member}_{kind}_relief_length"),
                )
                if amount > 0 and length <= 0:
                    raise GearpipeError(
                        f"{member}_{kind}_relief_length: must be positive when {member}_{kind}_relief > 0"
                    )


@dataclass(frozen=True)
class Misalignment:
    """Shaft misalignment of the gear relative to the pinion, as angles [rad].

    ``in_plane`` tilts the gear axis in the plane of the two axes (ISO 6336 f_Σδ over the face
    width), ``out_of_plane`` perpendicular to it (f_Σβ). Their components normal to the contact
    lines give a separation that grows linearly across the face.
    """

    in_plane: float = 0.0
    out_of_plane: float = 0.0

    def __post_init__(self):
        check_fields(self)
        for name in ("in_plane", "out_of_plane"):
            if abs(getattr(self, name)) > MAX_TILT:
                raise GearpipeError(
                    f"{name}: {getattr(self, name):g} rad is beyond any shaft misalignment (|tilt| ≤ {MAX_TILT:g} "
                    "rad); the tilts are in radians, not degrees"
                )


#: Largest shaft tilt [rad]: 10 mrad (0.57°) is ten times what ISO 6336 grades allow.
MAX_TILT = 0.01


@dataclass(frozen=True)
class GearPairGeometry:
    """Standard data of an involute spur or helical gear pair, SI units and degrees.

    Attributes
    ----------
    pinion_teeth, gear_teeth : int
        z1, z2 (external gears).
    normal_module : float
        m_n [m].
    normal_pressure_angle : float
        α_n [deg].
    helix_angle : float
        β [deg] of the pinion at the reference circle; positive for a right-hand pinion (the
        gear is left-hand); 0 for spur.
    face_width : float
        Common face width b [m].
    pinion_shift, gear_shift : float
        Profile shift coefficients x1, x2.
    addendum_factor, dedendum_factor : float
        h_a*, h_f* of the basic rack (tip radius r + m_n (h_a* + x), root radius
        r − m_n (h_f* − x)); the generating tool's straight flank reaches h_a* below the pitch
        line (its tip rounding takes the rest of h_f*).
    pinion_tip_radius, gear_tip_radius : float or None
        r_a [m]; None for the standard value.
    centre_distance : float or None
        Operating centre distance a [m]; None for zero backlash (a from inv α_wt).
    virtual : bool
        The virtual cylindrical pair of a bevel or hypoid pair (ISO 10300): tooth numbers
        need not be whole.
    pinion_thickness_modification, gear_thickness_modification : float
        x_sm1, x_sm2: the normal tooth thickness at the reference circle is
        m_n (π/2 + 2 x tan α_n + 2 x_sm) (ISO 23509's thickness modification coefficient, as a
        cutter's point width or a tooth-thickness allowance gives it): the generating rack's
        tooth is thinner by 2 x_sm m_n, its depth the same, so tip and root radii do not change.
        Default 0.
    """

    pinion_teeth: int
    gear_teeth: int
    normal_module: float
    normal_pressure_angle: float = 20.0
    helix_angle: float = 0.0
    face_width: float = 20e-3
    pinion_shift: float = 0.0
    gear_shift: float = 0.0
    addendum_factor: float = 1.0
    dedendum_factor: float = 1.25
    pinion_tip_radius: float | None = None
    gear_tip_radius: float | None = None
    centre_distance: float | None = None
    virtual: bool = False
    pinion_thickness_modification: float = 0.0
    gear_thickness_modification: float = 0.0

    def __post_init__(self):
        # Types first (a whole number of teeth, finite numbers), then ranges, then geometry.
        check_fields(self, real=("pinion_teeth", "gear_teeth") if self.virtual else ())
        check_teeth(self, 5, high=not self.virtual)
        check_positive(
            self, ("normal_module", "face_width", "pinion_tip_radius", "gear_tip_radius", "centre_distance"), "m"
        )
        check_positive(self, ("addendum_factor", "dedendum_factor"))
        if not 5.0 <= self.normal_pressure_angle <= 45.0:
            raise GearpipeError(f"normal_pressure_angle: {self.normal_pressure_angle:g}° outside 5–45°")
        if not abs(self.helix_angle) < 60.0:
            raise GearpipeError(f"helix_angle: {self.helix_angle:g}° is not below 60° in magnitude")
        if self.dedendum_factor <= self.addendum_factor:
            raise GearpipeError(
                f"dedendum_factor: {self.dedendum_factor:g} must exceed addendum_factor "
                f"{self.addendum_factor:g} (no tip clearance)"
            )
        self._check_generation()
        self._check_mesh()

    # ---- derived quantities ---------------------------------------------------------------
    @property
    def teeth(self) -> tuple[float, float]:
        return self.pinion_teeth, self.gear_teeth

    @property
    def shifts(self) -> tuple[float, float]:
        return self.pinion_shift, self.gear_shift

    @property
    def thickness_modifications(self) -> tuple[float, float]:
        return self.pinion_thickness_modification, self.gear_thickness_modification

    @property
    def beta(self) -> float:
        """Reference helix angle β [rad]."""
        return math.radians(self.helix_angle)

    @property
    def alpha_n(self) -> float:
        return math.radians(self.normal_pressure_angle)

    @property
    def alpha_t(self) -> float:
        """Transverse pressure angle, tan α_t = tan α_n / cos β."""
        return math.atan(math.tan(self.alpha_n) / math.cos(self.beta))

    @property
    def transverse_module(self) -> float:
        return self.normal_module / math.cos(self.beta)

    @property
    def base_helix_angle(self) -> float:
        """β_b [rad], tan β_b = tan β cos α_t (signed like β)."""
        return math.atan(math.tan(self.beta) * math.cos(self.alpha_t))

    @property
    def reference_radii(self) -> tuple[float, float]:
        return tuple(z * self.transverse_module / 2 for z in self.teeth)

    @property
    def base_radii(self) -> tuple[float, float]:
        return tuple(r * math.cos(self.alpha_t) for r in self.reference_radii)

    @property
    def tip_radii(self) -> tuple[float, float]:
        given = (self.pinion_tip_radius, self.gear_tip_radius)
        return tuple(
            g if g is not None else r + self.normal_module * (self.addendum_factor + x)
            for g, r, x in zip(given, self.reference_radii, self.shifts)
        )

    @property
    def root_radii(self) -> tuple[float, float]:
        return tuple(
            r - self.normal_module * (self.dedendum_factor - x) for r, x in zip(self.reference_radii, self.shifts)
        )

    @property
    def working_pressure_angle(self) -> float:
        """α_wt [rad]: cos α_wt = (r_b1 + r_b2)/a."""
        return math.acos(sum(self.base_radii) / self.operating_centre_distance)

    @property
    def operating_centre_distance(self) -> float:
        if self.centre_distance is not None:
            return self.centre_distance
        return self.zero_backlash_centre_distance

    @property
    def base_pitch(self) -> float:
        """Transverse base pitch p_bt = π m_t cos α_t [m]."""
        return math.pi * self.transverse_module * math.cos(self.alpha_t)

    @property
    def line_of_action_length(self) -> float:
        """T1T2 = a sin α_wt: between the tangency points on the two base circles [m]."""
        return self.operating_centre_distance * math.sin(self.working_pressure_angle)

    def roll_length(self, radius, member: int):
        """Distance along the line of action from member's tangency point to radius ``radius``."""
        rb = self.base_radii[member]
        return np.sqrt(np.asarray(radius, dtype=float) ** 2 - rb**2)

    @property
    def path_of_contact(self) -> tuple[float, float]:
        """(s_A, s_E): start and end of contact, measured from T1 along the line of action [m]."""
        return (
            self.line_of_action_length - float(self.roll_length(self.tip_radii[1], 1)),
            float(self.roll_length(self.tip_radii[0], 0)),
        )

    @property
    def transverse_contact_ratio(self) -> float:
        s_a, s_e = self.path_of_contact
        return (s_e - s_a) / self.base_pitch

    @property
    def overlap_ratio(self) -> float:
        """ε_β = b |sin β| / (π m_n)."""
        return self.face_width * abs(math.sin(self.beta)) / (math.pi * self.normal_module)

    def form_roll_length(self, member: int) -> float:
        """Roll length of the form circle, where the generated involute begins [m].

        The basic rack's straight flank ends h_a* m_n below its pitch line (ISO 53); in
        generation it meets the involute at T P − (h_a* − x) m_n / sin α_t along the generating
        line of action (P the reference pitch point).
        """
        r = self.reference_radii[member]
        x = self.shifts[member]
        return r * math.sin(self.alpha_t) - (self.addendum_factor - x) * self.normal_module / math.sin(self.alpha_t)

    def half_thickness_angle(self, radius, member: int):
        """Half the angular tooth thickness ψ at ``radius`` on the involute [rad] (ISO 21771)."""
        z, x = self.teeth[member], self.shifts[member]
        psi_ref = (math.pi / 2 + 2 * x * math.tan(self.alpha_n) + 2 * self.thickness_modifications[member]) / z
        alpha = np.arccos(self.base_radii[member] / np.asarray(radius, dtype=float))
        return psi_ref + involute(self.alpha_t) - involute(alpha)

    def normal_section(self) -> GearPairGeometry:
        """The virtual spur gears of the normal section (ISO 6336-1: z_n = z / (cos²β_b cos β),
        d_n = d / cos²β_b), with the normal module, pressure angle, shifts and rack factors, and
        the tip radii the same height above the reference circle: the teeth a helical tooth's
        compliance is computed on (docs/tca.md §2). Each member's tooth is checked (undercut,
        pointed tip); the two are not a pair that meshes (no centre distance, contact ratio or
        clearance is checked: a valid helical pair's sections need not mesh as spur gears). A
        spur pair is its own normal section."""
        if self.helix_angle == 0.0:
            return self
        factor = math.cos(self.base_helix_angle) ** 2 * math.cos(self.beta)
        r = self.reference_radii
        tips = [
            None if given is None else given - r[i] + r[i] / math.cos(self.base_helix_angle) ** 2
            for i, given in enumerate((self.pinion_tip_radius, self.gear_tip_radius))
        ]
        values = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}
        values.update(
            pinion_teeth=self.pinion_teeth / factor,
            gear_teeth=self.gear_teeth / factor,
            helix_angle=0.0,
            pinion_tip_radius=tips[0],
            gear_tip_radius=tips[1],
            centre_distance=None,
            virtual=True,
        )
        section = object.__new__(GearPairGeometry)
        for name, value in values.items():
            object.__setattr__(section, name, value)
        section._check_generation()
        return section

    # ---- checks: each raises a one-line error naming the parameter -------------------------
    def _check_generation(self):
        names = ("pinion", "gear")
        for i, name in enumerate(names):
            rf = self.root_radii[i]
            if rf <= 0:
                raise GearpipeError(
                    f"dedendum_factor: {self.dedendum_factor:g} puts the {name} root circle at {rf:.4g} m, "
                    f"not above the axis (with {name}_shift {self.shifts[i]:g}: the dedendum must stay below "
                    f"{self.reference_radii[i] / self.normal_module + self.shifts[i]:.4g} modules)"
                )
            # Undercut: the rack's straight flank ends below the base tangency point (ISO 21771).
            if self.form_roll_length(i) < -1e-12 * self.normal_module:
                z_min = 2 * (self.addendum_factor - self.shifts[i]) * math.cos(self.beta) / math.sin(self.alpha_t) ** 2
                raise GearpipeError(
                    f"{name}_shift: {name} with {self.teeth[i]:.4g} teeth and x = {self.shifts[i]:g} is "
                    f"undercut (needs ≥ {z_min:.1f} teeth or more profile shift)"
                )
            ra = self.tip_radii[i]
            if ra <= self.base_radii[i]:
                raise GearpipeError(f"{name}_tip_radius: {ra:g} m is inside the base circle {self.base_radii[i]:g} m")
            if float(self.half_thickness_angle(ra, i)) <= 0:
                raise GearpipeError(
                    f"{name}_tip_radius: the {name} teeth are pointed below the tip radius {ra:g} m "
                    f"(reduce {name}_shift or the tip radius)"
                )

    @property
    def zero_backlash_centre_distance(self) -> float:
        """The centre distance at which the flanks of these shifts meet on both sides [m] (inv α_wt)."""
        z1, z2 = self.teeth
        spread = math.tan(self.alpha_n) * sum(self.shifts) + sum(self.thickness_modifications)
        inv_awt = involute(self.alpha_t) + 2 * spread / (z1 + z2)
        return sum(self.base_radii) / math.cos(_inverse_involute(float(inv_awt)))

    def _check_mesh(self):
        a = self.operating_centre_distance
        a0 = self.zero_backlash_centre_distance
        if self.centre_distance is not None and a < a0 * (1 - 1e-9):
            raise GearpipeError(
                f"centre_distance: {a:.6g} m is below the zero-backlash centre distance {a0:.6g} m of these "
                "teeth and shifts (the flanks would overlap: negative backlash); give at least that, or "
                "leave it out for zero backlash"
            )
        if a <= sum(self.base_radii):
            raise GearpipeError(
                f"centre_distance: {a:g} m does not exceed the sum of the base radii {sum(self.base_radii):g} m"
            )
        if a <= self.tip_radii[0] + self.root_radii[1] or a <= self.tip_radii[1] + self.root_radii[0]:
            raise GearpipeError(
                f"centre_distance: {a:g} m leaves no tip clearance (a tip reaches the mating root circle)"
            )
        s_a, s_e = self.path_of_contact
        big = self.line_of_action_length
        if s_a < max(self.form_roll_length(0), 0.0):
            raise GearpipeError(
                "gear_tip_radius: interference, the gear tip meets the pinion below its form circle "
                "(reduce the gear tip radius or add pinion profile shift)"
            )
        if big - s_e < max(self.form_roll_length(1), 0.0):
            raise GearpipeError(
                "pinion_tip_radius: interference, the pinion tip meets the gear below its form circle "
                "(reduce the pinion tip radius or add gear profile shift)"
            )
        # Contact ratio below 1: the mesh loses contact. A spur pair can only lengthen its path
        # of contact (tip radii); a helical pair can also overlap more (face width).
        total = self.transverse_contact_ratio + self.overlap_ratio
        if total < 1.0:
            name = "pinion_tip_radius" if self.helix_angle == 0.0 else "face_width"
            raise GearpipeError(f"{name}: contact ratio {total:.3f} is below 1, the mesh loses contact")

    def check_modifications(self, mods: FlankModifications) -> None:
        """Raise if a relief is longer than the active profile, or an amount (relief, crowning,
        lead slope) deeper than the tooth ((h_a* + h_f*) m_n): a unit slip, never a modification."""
        depth = (self.addendum_factor + self.dedendum_factor) * self.normal_module
        for name in (
            "pinion_tip_relief",
            "gear_tip_relief",
            "pinion_root_relief",
            "gear_root_relief",
            "profile_crowning",
            "lead_crowning",
            "lead_slope",
        ):
            amount = getattr(mods, name)
            if abs(amount) > depth:
                raise GearpipeError(
                    f"{name}: {amount:g} m is more than the tooth depth {depth:.4g} m ((addendum_factor + "
                    "dedendum_factor) × normal_module): modifications are material removed from the flank, "
                    "typically some µm (check the unit: m)"
                )
        s_a, s_e = self.path_of_contact
        active = s_e - s_a
        for name in ("pinion_tip", "gear_tip", "pinion_root", "gear_root"):
            length = getattr(mods, f"{name}_relief_length")
            if length > active:
                raise GearpipeError(
                    f"{name}_relief_length: {length:g} m is longer than the active profile {active:g} m"
                )

    @classmethod
    def from_dict(cls, data: dict) -> GearPairGeometry:
        """From a mapping with the field names (unknown keys are an error naming them)."""
        known = {f for f in cls.__dataclass_fields__}
        unknown = sorted(set(data) - known)
        if unknown:
            raise GearpipeError(f"{unknown[0]}: not a gear geometry parameter")
        return cls(**data)


def separation(
    geom: GearPairGeometry,
    s,
    y,
    mods: FlankModifications,
    misalignment: Misalignment = Misalignment(),
    coast: bool = False,
):
    """Initial separation [m] of the flanks at roll length ``s`` from T1 and face position ``y``.

    Parameters
    ----------
    s, y : array_like
        Position in the plane of action: ``s`` along the transverse line of action from the
        pinion's tangency point, ``y`` across the face from 0 to b.
    coast : bool
        The coast flank: the line of action is the mirror image in the plane of the axes, so the
        out-of-plane misalignment enters with the opposite sign.
    """
    s, y = np.broadcast_arrays(np.asarray(s, dtype=float), np.asarray(y, dtype=float))
    s_a, s_e = geom.path_of_contact
    power = 1.0 if mods.relief_shape == "linear" else 2.0
    gap = np.zeros(s.shape)

    def ramp(distance, length):  # 0 at the start of the relief, 1 where the amount is reached
        return np.clip(distance / length, 0.0, None) ** power if length > 0 else np.zeros(s.shape)

    # The pinion's tip and the gear's root meet at the end of contact, the gear's tip and the
    # pinion's root at the start.
    gap += mods.pinion_tip_relief * ramp(s - (s_e - mods.pinion_tip_relief_length), mods.pinion_tip_relief_length)
    gap += mods.gear_root_relief * ramp(s - (s_e - mods.gear_root_relief_length), mods.gear_root_relief_length)
    gap += mods.gear_tip_relief * ramp((s_a + mods.gear_tip_relief_length) - s, mods.gear_tip_relief_length)
    gap += mods.pinion_root_relief * ramp((s_a + mods.pinion_root_relief_length) - s, mods.pinion_root_relief_length)
    gap += mods.profile_crowning * ((2 * s - s_a - s_e) / (s_e - s_a)) ** 2
    b = geom.face_width
    gap += mods.lead_crowning * ((2 * y - b) / b) ** 2
    # Misalignment and lead slope: separation linear across the face, zero at its middle.
    # The gear axis tilted by γ moves the gear flank at face position y by γ (y − b/2); its
    # component along the transverse line of action (sin α_wt, ±cos α_wt) opens the flanks.
    alpha = geom.working_pressure_angle
    side = -1.0 if coast else 1.0
    tilt = misalignment.in_plane * math.sin(alpha) + side * misalignment.out_of_plane * math.cos(alpha)
    gap += (mods.lead_slope / b + tilt * math.cos(geom.base_helix_angle)) * (y - b / 2)
    return gap


@dataclass(frozen=True)
class ContactGrid:
    """Potential contact cells in the plane of action for a set of roll angles.

    The face is divided into ``face_cells`` transverse slices; a tooth pair's contact line
    crosses slice j along a segment, so each cell is (roll angle, tooth pair, slice). A
    segment cut by an end of the path of contact keeps only its part inside the path (its
    length and centre are those of that part), so the total contact length varies smoothly
    with roll angle; cells wholly outside are left out.

    Attributes
    ----------
    roll_angle : ndarray
        Pinion roll angle of each cell [rad].
    roll_index, pair, slice : ndarray of int
        Roll angle number, tooth pair number and face slice of each cell.
    s, y : ndarray
        Roll length from T1 [m] and face position [m] of the cell centre.
    length : ndarray
        Length of contact line of each cell (Δy / cos β_b where it is whole) [m].
    slice_width : float
        Δy [m].
    roll_angles : ndarray
        The roll angles of the grid [rad].
    """

    roll_angle: np.ndarray
    roll_index: np.ndarray
    pair: np.ndarray
    slice: np.ndarray
    s: np.ndarray
    y: np.ndarray
    length: np.ndarray
    slice_width: float
    roll_angles: np.ndarray = field(repr=False)


def contact_grid(
    geom: GearPairGeometry, roll_angles: int = 64, face_cells: int = 50, coast: bool = False
) -> ContactGrid:
    """Cells on the contact lines at ``roll_angles`` evenly spaced roll angles of one mesh cycle.

    Tooth pair k's contact line at pinion roll φ is s = s_A + r_b1 φ + k p_bt − y tan β_b
    (a straight line in the plane of action, inclined at the base helix angle).
    """
    if roll_angles < 8:
        raise GearpipeError(f"roll_angles: {roll_angles}; at least 8 per mesh cycle are needed")
    if face_cells < 1:
        raise GearpipeError(f"face_cells: {face_cells} must be at least 1")
    s_a, s_e = geom.path_of_contact
    rb1 = geom.base_radii[0]
    beta_b = geom.base_helix_angle * (-1.0 if coast else 1.0)
    tan_bb = math.tan(beta_b)
    dy = geom.face_width / face_cells
    y = (np.arange(face_cells) + 0.5) * dy
    cycle = 2 * math.pi / geom.pinion_teeth
    phi = np.arange(roll_angles) * cycle / roll_angles
    # Tooth pairs whose line can touch the path: enough to cover the path plus the helix shift.
    shift = geom.face_width * abs(tan_bb)
    k = np.arange(
        -int(math.ceil((s_e - s_a + shift) / geom.base_pitch)) - 1, int(math.ceil(shift / geom.base_pitch)) + 2
    )
    S = s_a + rb1 * phi[:, None, None] + k[None, :, None] * geom.base_pitch - y[None, None, :] * tan_bb
    ds = dy * abs(tan_bb)  # extent of one cell's segment along s
    if ds > 0:
        lo, hi = np.maximum(S - ds / 2, s_a), np.minimum(S + ds / 2, s_e)
        fraction = np.clip((hi - lo) / ds, 0.0, 1.0)
        centre = (lo + hi) / 2
    else:
        # Closed at the start, open at the end: a pair leaving at s_E is the next one entering at s_A.
        fraction = ((S >= s_a - 1e-12 * geom.base_pitch) & (S < s_e - 1e-12 * geom.base_pitch)).astype(float)
        centre = S
    i, p, j = np.nonzero(fraction > 1e-9)
    s_cell = centre[i, p, j]
    y_cell = y[j] - (s_cell - S[i, p, j]) / tan_bb if ds > 0 else y[j]
    return ContactGrid(
        roll_angle=phi[i],
        roll_index=i,
        pair=k[p],
        slice=j,
        s=s_cell,
        y=y_cell,
        length=fraction[i, p, j] * dy / math.cos(beta_b),
        slice_width=dy,
        roll_angles=phi,
    )


def plane_of_action_frame(geom: GearPairGeometry):
    """Frame of the table: pinion axis z through the origin, gear axis z through (a, 0, 0).

    Returns the pinion tangency point T1, the transverse line-of-action direction u of the
    drive flank and the axial unit vector; a point of the plane of action is
    T1 + s u + (y − b/2) e_z.
    """
    alpha = geom.working_pressure_angle
    rb1 = geom.base_radii[0]
    u = np.array([math.sin(alpha), math.cos(alpha), 0.0])
    t1 = rb1 * np.array([math.cos(alpha), -math.sin(alpha), 0.0])
    return t1, u, np.array([0.0, 0.0, 1.0])


def rack_fillet(geom: GearPairGeometry, member: int, samples: int = 20001):
    """The trochoidal root fillet a member gets from the basic rack (ISO 53), as points (r, θ)
    from the root circle to the start of the involute: r [m] from the gear centre, θ [rad]
    from the middle of the tooth space towards the tooth.

    The rack's tip is rounded with ρ = (h_f* − h_a*) m_n / (1 − sin α_t), tangent to its tip
    line h_f* m_n and to its straight flank, which ends h_a* m_n below the pitch line (the
    form circle). Rolling the rack (datum line at r + x m_t) on the reference circle, the round's
    centre traces a trochoid; the fillet is the envelope of the round, the trochoid offset by ρ,
    kept where the round touches between its tangencies to the tip line and to the flank and
    on its own side of the space's middle (where a thin rack tooth's two rounds overlap, the
    fillets meet at the middle, above the root circle).
    """
    m, alpha = geom.transverse_module, geom.alpha_t
    r, x = geom.reference_radii[member], geom.shifts[member]
    h_a, h_f = geom.addendum_factor * geom.normal_module, geom.dedendum_factor * geom.normal_module
    rho = (h_f - h_a) / (1 - math.sin(alpha))
    yc = -h_f + rho
    # The round's centre in the rack frame; a thicker tooth is cut by a thinner rack tooth.
    x_sm = geom.thickness_modifications[member]
    xc = math.pi * m / 4 - x_sm * m + yc * math.tan(alpha) - rho / math.cos(alpha)
    phi = np.linspace(-3.6, 3.6, samples) * math.pi / geom.teeth[member]
    c, s = np.cos(phi), np.sin(phi)
    fx, fy = xc - r * phi, r + x * m + yc  # the centre in the fixed frame; the gear turned by φ
    cx, cy = c * fx + s * fy, -s * fx + c * fy  # ... in the gear's
    dx, dy = -s * fx - r * c + c * fy, -c * fx + r * s - s * fy
    length = np.hypot(dx, dy)
    nx, ny = -dy / length, dx / length  # towards the gear's material
    px, py = cx + rho * nx, cy + rho * ny
    # The round's normal there, in the rack frame: between the tip line's (−90°) and the flank's (−α).
    angle = np.degrees(np.arctan2(s * nx + c * ny, c * nx - s * ny))
    keep = (angle >= -90.0 - 1e-9) & (angle <= -math.degrees(alpha) + 1e-9)
    radius, theta = np.hypot(px[keep], py[keep]), np.arctan2(px[keep], py[keep])
    # Where the rack's two tip rounds overlap (a thin rack tooth: large pressure angles or
    # thickness modifications), each round's envelope would run past the middle of the space,
    # which the other round has cut away: the two fillets meet there, above the root circle.
    inside = theta >= 0.0
    radius, theta = radius[inside], theta[inside]
    order = np.argsort(radius)
    return radius[order], theta[order]


def half_tooth(geom: GearPairGeometry, member: int, fillet_points: int = 40, involute_points: int = 60):
    """The outline of half a tooth and half a space, as (r, ψ) [m, rad] with ψ from the tooth's
    middle: from the middle of the space (ψ = π/z) along the root circle, the trochoidal fillet
    (:func:`rack_fillet`), the involute and the tip circle to the middle of the tooth (ψ = 0)."""
    z = geom.teeth[member]
    r_f, theta_f = rack_fillet(geom, member)
    pick = np.unique(np.linspace(0, len(r_f) - 1, fillet_points).astype(int))
    r_f, psi_f = r_f[pick], math.pi / z - theta_f[pick]
    # Along the root circle to the fillet, unless the fillets meet above it (rack_fillet).
    on_root = r_f[0] <= geom.root_radii[member] + 1e-3 * geom.normal_module
    root = np.linspace(math.pi / z, psi_f[0], 6)[:-1] if on_root else np.zeros(0)
    r_inv = np.linspace(r_f[-1], geom.tip_radii[member], involute_points)[1:]
    psi_inv = geom.half_thickness_angle(r_inv, member)
    tip = np.linspace(psi_inv[-1], 0.0, 8)[1:]
    r = np.concatenate([np.full(len(root), geom.root_radii[member]), r_f, r_inv, np.full(len(tip), r_inv[-1])])
    return r, np.concatenate([root, psi_f, psi_inv, tip])


def tooth_outline(geom: GearPairGeometry, member: int):
    """One tooth from the middle of the space before it to the middle of the space after it:
    (r, θ) [m, rad], θ from the tooth's middle (:func:`half_tooth` and its mirror image)."""
    r, psi = half_tooth(geom, member)
    return np.concatenate([r, r[::-1][1:]]), np.concatenate([-psi, psi[::-1][1:]])
