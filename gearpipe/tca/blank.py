"""Bevel and hypoid gear blanks by ISO 23509:2016: pitch cones (its Clause 6) and gear
dimensions (its Clause 7) from the data a designer has.

Two pitch-cone methods of face milling are here: method 0 (bevel gears without offset, the
pitch cones of the ratio and the shaft angle) and method 1 (Gleason's hypoid method: the wheel
offset angle η is iterated until the limit radius of lengthwise curvature ρ_lim of the pitch
cones at the mean point equals the cutter radius, the lengthwise radius of curvature of a
face-milled tooth). Face hobbing (methods 2 and 3) is not here yet.

Lengths are in millimetres and angles in degrees, as the standard states its data and its
worked samples (Annex F), so that a blank can be checked against a gear data sheet line by
line; the flanks and the contact analysis take metres. Each quantity has the standard's symbol
(``delta1`` δ1, ``zeta_mp`` ζmp, ...) and its formula number (``formula`` column of
:meth:`Blank.to_pandas`). Where a formula divides by the offset (method 1), a zero offset is
refused: that pair is a bevel pair, method 0. docs/tca.md §8 lists the choices.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import MISSING, dataclass, fields

import numpy as np

from ..errors import GearpipeError
from .checks import check_fields, check_teeth

#: The pitch-cone methods implemented (ISO 23509 numbering).
METHODS = (0, 1)
#: Backlash as the tooth thickness allowance is given: outer normal j_en, outer transverse of
#: the wheel j_et2, mean normal j_mn, mean transverse of the wheel j_mt2, or none (the
#: theoretical thickness).
BACKLASH_KINDS = ("outer_normal", "outer_transverse", "mean_normal", "mean_transverse", "none")
#: The tooth depths as data type II (ISO 23509 Table 4), and the type I keys they give.
DEPTH_FACTORS = ("mean_addendum_factor", "depth_factor", "clearance_factor", "thickness_factor")
TYPE_I_DEPTHS = ("profile_shift", "addendum_factor", "dedendum_factor", "thickness_modification")


_deg, _rad = math.degrees, math.radians


# The standard states its formulae in degrees; so does the blank, in these.
def sind(x: float) -> float:
    return math.sin(math.radians(x))


def cosd(x: float) -> float:
    return math.cos(math.radians(x))


def tand(x: float) -> float:
    return math.tan(math.radians(x))


def asind(x: float) -> float:
    """arcsin in degrees; NaN outside [−1, 1], which :func:`blank` refuses naming a key."""
    return math.degrees(math.asin(x)) if abs(x) <= 1.0 else math.nan


def atand(x: float) -> float:
    return math.degrees(math.atan(x))


@dataclass(frozen=True)
class BlankDesign:
    """What a designer gives for a bevel or hypoid blank (ISO 23509 Table 2 and Table 3, data
    type I; :meth:`from_depth_factors` takes data type II).

    Attributes
    ----------
    pinion_teeth, gear_teeth : int
        z1, z2.
    gear_outer_pitch_diameter : float
        d_e2 [mm].
    face_width : float
        b2, the wheel's face width [mm].
    spiral_angle : float
        Method 0: the mean spiral angle β_m1 = β_m2 [deg]. Method 1: the desired mean spiral
        angle of the pinion β_Δ1 [deg] (the method returns the β_m1 it reaches, within a
        thousandth of a degree).
    cutter_radius : float
        r_c0, the face-milling cutter's mean radius [mm].
    method : int
        0 or 1 (:data:`METHODS`).
    shaft_angle : float
        Σ [deg].
    offset : float
        a, the hypoid offset [mm] (0 for method 0; positive for method 1, the pinion below the
        wheel centre for a left-hand pinion).
    drive_pressure_angle, coast_pressure_angle : float
        Nominal design pressure angles α_dD, α_dC [deg].
    limit_pressure_factor : float
        f_αlim, the share of the limit pressure angle put onto the flanks (Eqs. 118–119):
        1 makes the effective pressure angles the design ones.
    profile_shift : float
        x_hm1, the pinion's profile shift coefficient (the wheel's is −x_hm1).
    addendum_factor, dedendum_factor : float
        k_hap, k_hfp of the basic crown gear.
    thickness_modification : float
        x_smn, the theoretical tooth-thickness modification coefficient.
    gear_addendum_angle, gear_dedendum_angle : float
        θ_a2, θ_f2 [deg]: the tooth taper of the wheel, as a data sheet gives it.
    backlash_kind : str
        One of :data:`BACKLASH_KINDS`.
    backlash : float
        Its value [mm].
    """

    pinion_teeth: int
    gear_teeth: int
    gear_outer_pitch_diameter: float
    face_width: float
    spiral_angle: float
    cutter_radius: float
    method: int = 1
    shaft_angle: float = 90.0
    offset: float = 0.0
    drive_pressure_angle: float = 20.0
    coast_pressure_angle: float = 20.0
    limit_pressure_factor: float = 1.0
    profile_shift: float = 0.0
    addendum_factor: float = 1.0
    dedendum_factor: float = 1.25
    thickness_modification: float = 0.0
    gear_addendum_angle: float = 0.0
    gear_dedendum_angle: float = 0.0
    backlash_kind: str = "none"
    backlash: float = 0.0

    def __post_init__(self):
        check_fields(self)
        if self.method not in METHODS:
            raise GearpipeError(
                f"method: {self.method!r} is not a pitch-cone method here; expected one of {list(METHODS)}"
            )
        check_teeth(self, 1)
        if self.gear_teeth < self.pinion_teeth:
            raise GearpipeError(
                f"gear_teeth: {self.gear_teeth} is fewer than pinion_teeth {self.pinion_teeth}; the wheel is the "
                "larger member (swap them)"
            )
        for name in ("gear_outer_pitch_diameter", "face_width", "cutter_radius"):
            if not getattr(self, name) > 0:
                raise GearpipeError(f"{name}: {getattr(self, name):g} mm is not positive")
        if not 0 < self.shaft_angle < 180:
            raise GearpipeError(f"shaft_angle: {self.shaft_angle:g}° outside (0, 180)°")
        if not 0 <= self.spiral_angle < 75:
            raise GearpipeError(f"spiral_angle: {self.spiral_angle:g}° outside [0, 75)°")
        for flank in ("drive", "coast"):
            alpha = getattr(self, f"{flank}_pressure_angle")
            if not 0 < alpha < 45:
                raise GearpipeError(f"{flank}_pressure_angle: {alpha:g}° outside (0, 45)°")
        if self.method == 0 and self.offset != 0:
            raise GearpipeError(
                f"offset: {self.offset:g} mm with method 0, which is for bevel pairs without offset; use method 1"
            )
        if self.method == 1 and not self.offset > 0:
            raise GearpipeError(
                f"offset: {self.offset:g} mm with method 1 (hypoid); expected a positive offset, or method 0 for a "
                "bevel pair without offset"
            )
        if self.method == 1 and self.spiral_angle == 0:
            raise GearpipeError("spiral_angle: 0° with method 1; a hypoid pinion has a spiral angle")
        if self.backlash_kind not in BACKLASH_KINDS:
            raise GearpipeError(f"backlash_kind: {self.backlash_kind!r}; expected one of {list(BACKLASH_KINDS)}")
        if self.backlash < 0:
            raise GearpipeError(f"backlash: {self.backlash:g} mm is negative")
        if not self.dedendum_factor > self.addendum_factor > 0:
            raise GearpipeError(
                f"dedendum_factor: {self.dedendum_factor:g} is not above addendum_factor {self.addendum_factor:g} "
                "(the difference is the clearance)"
            )

    @classmethod
    def from_dict(cls, data: Mapping) -> BlankDesign:
        """From a mapping of design keys, the tooth depths as data type I or type II
        (:data:`DEPTH_FACTORS`); an unknown or missing key is a one-line error naming it."""
        type_ii = any(k in data for k in DEPTH_FACTORS)
        own = [f for f in fields(cls) if not (type_ii and f.name in TYPE_I_DEPTHS)]
        known = {f.name for f in own} | (set(DEPTH_FACTORS) if type_ii else set())
        for key in data:
            if key not in known:
                raise GearpipeError(f"{key}: not a key of a blank design here; expected one of {sorted(known)}")
        required = [f.name for f in own if f.default is MISSING] + (list(DEPTH_FACTORS) if type_ii else [])
        for key in required:
            if key not in data:
                raise GearpipeError(f"{key}: missing from the blank design (docs/tca.md §8)")
        return cls.from_depth_factors(**data) if type_ii else cls(**data)

    @classmethod
    def from_depth_factors(
        cls,
        *,
        mean_addendum_factor: float,
        depth_factor: float,
        clearance_factor: float,
        thickness_factor: float,
        **others,
    ) -> BlankDesign:
        """A design from data type II (ISO 23509 Table 4): the wheel's mean addendum factor
        c_ham, the depth factor k_d, the clearance factor k_c and the thickness factor k_t."""
        return cls(
            addendum_factor=depth_factor / 2.0,
            profile_shift=depth_factor * (0.5 - mean_addendum_factor),
            dedendum_factor=depth_factor * (clearance_factor + 0.5),
            thickness_modification=thickness_factor / 2.0,
            **others,
        )


@dataclass(frozen=True)
class PitchCones:
    """The pitch cones at the mean point (ISO 23509 Clause 6, the output common to its
    methods): mean cone distances R_m1, R_m2 [mm], pitch angles δ1, δ2 and mean spiral angles
    β_m1, β_m2 [deg], and the face width factor c_be2 (the share of b2 outside the mean point)."""

    u: float
    delta1: float
    delta2: float
    Rm1: float
    Rm2: float
    beta_m1: float
    beta_m2: float
    c_be2: float
    #: What the method iterated on (method 1: the wheel offset angle η [deg]).
    iterate: float = math.nan


def pitch_cones(design: BlankDesign) -> PitchCones:
    """The pitch cones of ``design`` by its method (ISO 23509 6.2.1 and 6.2.2)."""
    if design.method == 0:
        return _pitch_cones_method_0(design)
    return _pitch_cones_method_1(design)


def _pitch_cones_method_0(d: BlankDesign) -> PitchCones:
    """Formulae (1)–(7): the cones of the ratio, the mean point mid face."""
    u = d.gear_teeth / d.pinion_teeth
    sigma = _rad(d.shaft_angle)
    delta1 = math.atan(math.sin(sigma) / (math.cos(sigma) + u))
    delta2 = sigma - delta1
    Re = d.gear_outer_pitch_diameter / (2.0 * math.sin(delta2))
    Rm = Re - d.face_width / 2.0
    return PitchCones(u, _deg(delta1), _deg(delta2), Rm, Rm, d.spiral_angle, d.spiral_angle, 0.5)


class _Method1:
    """Gleason's hypoid pitch cones, formulae (8)–(41): everything but the wheel offset angle η
    follows from the data in closed form; :meth:`cones` evaluates them for one η."""

    def __init__(self, d: BlankDesign):
        self.d = d
        self.u = d.gear_teeth / d.pinion_teeth
        self.beta_wanted = _rad(d.spiral_angle)
        self.dsigma = _rad(d.shaft_angle - 90.0)
        a, u, ds = d.offset, self.u, self.dsigma
        delta_int2 = math.atan(u * math.cos(ds) / (1.2 * (1.0 - u * math.sin(ds))))
        self.r_mpt2 = (d.gear_outer_pitch_diameter - d.face_width * math.sin(delta_int2)) / 2.0
        if not self.r_mpt2 > 0:
            raise GearpipeError(_past_apex(d))
        ratio = a * math.sin(delta_int2) / self.r_mpt2
        if not ratio < 1.0:
            raise GearpipeError(
                f"offset: {a:g} mm is not below the wheel's mean pitch radius {self.r_mpt2:.4g} mm over sin δ2 "
                "(no pitch cones reach it); expected an offset of at most about a quarter of the wheel's diameter"
            )
        eps_i = math.asin(ratio)
        self.K1 = math.tan(self.beta_wanted) * math.sin(eps_i) + math.cos(eps_i)
        self.r_mn1 = self.r_mpt2 * self.K1 / u
        self.eta_start = math.atan(
            a / (self.r_mpt2 * (math.tan(delta_int2) * math.cos(ds) - math.sin(ds)) + self.r_mn1)
        )

    def cones(self, eta: float) -> dict | None:
        """Formulae (17)–(33) at wheel offset angle ``eta`` [rad]; None where they have no
        real value (η outside the pair's range)."""
        d, u, ds = self.d, self.u, self.dsigma
        try:
            eps2 = math.asin((d.offset - self.r_mn1 * math.sin(eta)) / self.r_mpt2)
            delta_int1 = math.atan(math.sin(eta) / (math.tan(eps2) * math.cos(ds)) + math.tan(ds) * math.cos(eta))
            eps2p = math.asin(math.sin(eps2) * math.cos(ds) / math.cos(delta_int1))
            beta_int1 = math.atan((self.K1 - math.cos(eps2p)) / math.sin(eps2p))
            dK = math.sin(eps2p) * (math.tan(self.beta_wanted) - math.tan(beta_int1))
            dr_mpt1 = self.r_mpt2 * dK / u
            eps1 = math.asin(math.sin(eps2) - dr_mpt1 / self.r_mpt2 * math.sin(eta))
            delta1 = math.atan(math.sin(eta) / (math.tan(eps1) * math.cos(ds)) + math.tan(ds) * math.cos(eta))
            eps1p = math.asin(math.sin(eps1) * math.cos(ds) / math.cos(delta1))
            beta1 = math.atan((self.K1 + dK - math.cos(eps1p)) / math.sin(eps1p))
            beta2 = beta1 - eps1p
            delta2 = math.atan(math.sin(eps1) / (math.tan(eta) * math.cos(ds)) + math.cos(eps1) * math.tan(ds))
            Rm1 = (self.r_mn1 + dr_mpt1) / math.sin(delta1)
            Rm2 = self.r_mpt2 / math.sin(delta2)
        except (ValueError, ZeroDivisionError):
            return None
        alpha_lim, rho_lim = limit_pressure_angle_and_radius(Rm1, Rm2, delta1, delta2, beta1, beta2, eps1p)
        return {
            "delta1": delta1,
            "delta2": delta2,
            "Rm1": Rm1,
            "Rm2": Rm2,
            "beta1": beta1,
            "beta2": beta2,
            "rho_lim": rho_lim,
        }

    def residual(self, eta: float) -> float:
        """ρ_mβ − ρ_lim [mm] (formula (40): a face-milled tooth's lengthwise radius is the
        cutter radius); NaN where the cones do not exist."""
        c = self.cones(eta)
        return math.nan if c is None else self.d.cutter_radius - c["rho_lim"]


def limit_pressure_angle_and_radius(Rm1, Rm2, delta1, delta2, beta1, beta2, zeta_mp) -> tuple[float, float]:
    """The limit pressure angle α_lim [rad] and the limit radius of lengthwise curvature
    ρ_lim [mm] of hypoid pitch cones at their mean point, formulae (32)/(117) and (33): the
    flank normal and lengthwise curvature for which pinion and wheel flanks osculate there
    (Wildhaber's limit normal). Angles in radians."""
    t1, t2 = math.tan(delta1), math.tan(delta2)
    alpha_lim = math.atan(
        -t1 * t2 / math.cos(zeta_mp) * (Rm1 * math.sin(beta1) - Rm2 * math.sin(beta2)) / (Rm1 * t1 + Rm2 * t2)
    )
    den = (
        -math.tan(alpha_lim) * (math.tan(beta1) / (Rm1 * t1) + math.tan(beta2) / (Rm2 * t2))
        + 1.0 / (Rm1 * math.cos(beta1))
        - 1.0 / (Rm2 * math.cos(beta2))
    )
    rho_lim = (math.tan(beta1) - math.tan(beta2)) / (math.cos(alpha_lim) * den)
    return alpha_lim, rho_lim


def _physical(c: dict | None) -> bool:
    """Whether pitch cones of :meth:`_Method1.cones` are those of a gear pair: positive pitch
    angles and cone distances, and a wheel spiral of the pinion's hand."""
    return c is not None and c["delta1"] > 0 and c["delta2"] > 0 and c["Rm1"] > 0 and c["Rm2"] > 0 and c["beta2"] > 0


def _pitch_cones_method_1(d: BlankDesign) -> PitchCones:
    from scipy.optimize import brentq

    m = _Method1(d)
    # ρ_lim(η) has poles (its denominator passes through zero) as well as roots, and away from
    # the pair's own cones other branches: every sign change on a fine scan is refined, and the
    # root kept is a true one (the residual vanishes there) of physical cones, the nearest to the
    # standard's starting value, formula (16). The standard stops its iteration at
    # |ρ_mβ/ρ_lim − 1| ≤ 0.01; here the root is taken to machine precision.
    grid = np.linspace(max(1e-6, 0.05 * m.eta_start), m.eta_start + _rad(40.0), 4001)
    res = np.array([m.residual(e) for e in grid])
    roots = []
    for i in np.flatnonzero(np.isfinite(res[:-1]) & np.isfinite(res[1:]) & (res[:-1] * res[1:] <= 0)):
        eta = brentq(m.residual, grid[i], grid[i + 1], xtol=1e-15, rtol=4 * np.finfo(float).eps, maxiter=200)
        if abs(m.residual(eta)) <= 1e-6 * d.cutter_radius and _physical(m.cones(eta)):
            roots.append(eta)
    if not roots:
        raise GearpipeError(
            f"cutter_radius: {d.cutter_radius:g} mm is a lengthwise curvature these pitch cones cannot reach "
            f"(ISO 23509 method 1 finds no wheel offset angle with ρ_lim = r_c0 for offset {d.offset:g} mm and "
            f"pinion spiral angle {d.spiral_angle:g}°); expected a cutter radius near 0.3–0.6 of the wheel's outer "
            "pitch diameter, another spiral angle, or for a small offset method 0"
        )
    eta = min(roots, key=lambda e: abs(e - m.eta_start))
    c = m.cones(eta)
    c_be2 = (d.gear_outer_pitch_diameter / (2.0 * math.sin(c["delta2"])) - c["Rm2"]) / d.face_width
    return PitchCones(
        m.u,
        _deg(c["delta1"]),
        _deg(c["delta2"]),
        c["Rm1"],
        c["Rm2"],
        _deg(c["beta1"]),
        _deg(c["beta2"]),
        c_be2,
        iterate=_deg(eta),
    )


#: Every quantity of a blank: symbol → (what it is, unit, ISO 23509 formula). The order is the
#: standard's.
QUANTITIES = {
    "u": ("gear ratio", "", "1, 8"),
    "delta1": ("pinion pitch angle", "deg", "2, 24"),
    "delta2": ("wheel pitch angle", "deg", "3, 28"),
    "Rm1": ("mean cone distance, pinion", "mm", "5, 29"),
    "Rm2": ("mean cone distance, wheel", "mm", "5, 30"),
    "beta_m1": ("mean spiral angle, pinion", "deg", "6, 26"),
    "beta_m2": ("mean spiral angle, wheel", "deg", "6, 27"),
    "c_be2": ("face width factor (share of b2 outside the mean point)", "", "7, 41"),
    "eta": ("wheel offset angle in the axial plane (method 1's iterate)", "deg", "16-28"),
    "dm1": ("mean pitch diameter, pinion", "mm", "110"),
    "dm2": ("mean pitch diameter, wheel", "mm", "111"),
    "zeta_m": ("pinion offset angle in the axial plane", "deg", "113"),
    "zeta_mp": ("pinion offset angle in the pitch plane", "deg", "114"),
    "ap": ("offset in the pitch plane", "mm", "115"),
    "m_mn": ("mean normal module", "mm", "116"),
    "alpha_lim": ("limit pressure angle", "deg", "117"),
    "alpha_nD": ("generated normal pressure angle, drive flank", "deg", "118"),
    "alpha_nC": ("generated normal pressure angle, coast flank", "deg", "119"),
    "alpha_eD": ("effective pressure angle, drive flank", "deg", "120"),
    "alpha_eC": ("effective pressure angle, coast flank", "deg", "121"),
    "Re2": ("outer pitch cone distance, wheel", "mm", "122"),
    "Ri2": ("inner pitch cone distance, wheel", "mm", "123"),
    "de2": ("outer pitch diameter, wheel", "mm", "124"),
    "di2": ("inner pitch diameter, wheel", "mm", "125"),
    "met2": ("outer transverse module, wheel", "mm", "126"),
    "be2": ("wheel face width from the mean point outwards", "mm", "127"),
    "bi2": ("wheel face width from the mean point inwards", "mm", "128"),
    "tzm1": ("crossing point to mean point along the pinion axis", "mm", "130"),
    "tzm2": ("crossing point to mean point along the wheel axis", "mm", "129"),
    "tz1": ("pitch apex beyond the crossing point, pinion", "mm", "131"),
    "tz2": ("pitch apex beyond the crossing point, wheel", "mm", "131"),
    "hmw": ("mean working depth", "mm", "132"),
    "ham1": ("mean addendum, pinion", "mm", "135"),
    "ham2": ("mean addendum, wheel", "mm", "133"),
    "hfm1": ("mean dedendum, pinion", "mm", "136"),
    "hfm2": ("mean dedendum, wheel", "mm", "134"),
    "c": ("clearance", "mm", "137"),
    "hm": ("mean whole depth", "mm", "138"),
    "theta_a2": ("addendum angle, wheel (given)", "deg", "-"),
    "theta_f2": ("dedendum angle, wheel (given)", "deg", "-"),
    "delta_a2": ("face angle, wheel", "deg", "140"),
    "delta_f2": ("root angle, wheel", "deg", "141"),
    "phi_R": ("auxiliary angle of the root plane", "deg", "142"),
    "phi_o": ("auxiliary angle of the face plane", "deg", "143"),
    "zeta_R": ("pinion offset angle in the root plane", "deg", "144"),
    "zeta_o": ("pinion offset angle in the face plane", "deg", "145"),
    "delta_a1": ("face angle, pinion", "deg", "146"),
    "delta_f1": ("root angle, pinion", "deg", "147"),
    "theta_a1": ("addendum angle, pinion", "deg", "148"),
    "theta_f1": ("dedendum angle, pinion", "deg", "149"),
    "tzF1": ("face apex beyond the crossing point, pinion", "mm", "152"),
    "tzF2": ("face apex beyond the crossing point, wheel", "mm", "150"),
    "tzR1": ("root apex beyond the crossing point, pinion", "mm", "153"),
    "tzR2": ("root apex beyond the crossing point, wheel", "mm", "151"),
    "bp1": ("pinion face width in the pitch plane", "mm", "154"),
    "b1A": ("pinion face width from the mean point to the front crown", "mm", "155"),
    "b1": ("pinion face width along the pitch cone", "mm", "156, 166"),
    "be1": ("pinion face width from the mean point outwards", "mm", "157, 164"),
    "bi1": ("pinion face width from the mean point inwards", "mm", "158, 165"),
    "Re21": ("wheel cone distance of the pinion's outer boundary point", "mm", "174"),
    "Ri21": ("wheel cone distance of the pinion's inner boundary point", "mm", "175"),
    "beta_e21": ("wheel spiral angle at the pinion's outer boundary point", "deg", "183"),
    "beta_i21": ("wheel spiral angle at the pinion's inner boundary point", "deg", "184"),
    "zeta_ep21": ("pinion offset angle in the pitch plane at the outer boundary point", "deg", "185"),
    "zeta_ip21": ("pinion offset angle in the pitch plane at the inner boundary point", "deg", "186"),
    "beta_e1": ("outer spiral angle, pinion", "deg", "187"),
    "beta_i1": ("inner spiral angle, pinion", "deg", "188"),
    "beta_e2": ("outer spiral angle, wheel", "deg", "193"),
    "beta_i2": ("inner spiral angle, wheel", "deg", "194"),
    "hae1": ("outer addendum, pinion", "mm", "195"),
    "hae2": ("outer addendum, wheel", "mm", "195"),
    "hfe1": ("outer dedendum, pinion", "mm", "196"),
    "hfe2": ("outer dedendum, wheel", "mm", "196"),
    "he1": ("outer whole depth, pinion", "mm", "197"),
    "he2": ("outer whole depth, wheel", "mm", "197"),
    "hai1": ("inner addendum, pinion", "mm", "198"),
    "hai2": ("inner addendum, wheel", "mm", "198"),
    "hfi1": ("inner dedendum, pinion", "mm", "199"),
    "hfi2": ("inner dedendum, wheel", "mm", "199"),
    "hi1": ("inner whole depth, pinion", "mm", "200"),
    "hi2": ("inner whole depth, wheel", "mm", "200"),
    "alpha_n": ("mean normal pressure angle (of the two flanks)", "deg", "201"),
    "xsm1": ("thickness modification coefficient with backlash, pinion", "", "202-205"),
    "xsm2": ("thickness modification coefficient with backlash, wheel", "", "207-210"),
    "smn1": ("mean normal circular tooth thickness, pinion", "mm", "206"),
    "smn2": ("mean normal circular tooth thickness, wheel", "mm", "211"),
    "smt1": ("mean transverse circular tooth thickness, pinion", "mm", "212"),
    "smt2": ("mean transverse circular tooth thickness, wheel", "mm", "212"),
    "dmn1": ("mean normal diameter, pinion", "mm", "213"),
    "dmn2": ("mean normal diameter, wheel", "mm", "213"),
    "smnc1": ("mean normal chordal tooth thickness, pinion", "mm", "214"),
    "smnc2": ("mean normal chordal tooth thickness, wheel", "mm", "214"),
    "hamc1": ("mean chordal addendum, pinion", "mm", "215"),
    "hamc2": ("mean chordal addendum, wheel", "mm", "215"),
    "Re1": ("outer pitch cone distance, pinion", "mm", "216"),
    "Ri1": ("inner pitch cone distance, pinion", "mm", "217"),
    "de1": ("outer pitch diameter, pinion", "mm", "218"),
    "di1": ("inner pitch diameter, pinion", "mm", "219"),
    "dae1": ("outside diameter, pinion", "mm", "220"),
    "dae2": ("outside diameter, wheel", "mm", "220"),
    "dfe1": ("outer root diameter, pinion", "mm", "221"),
    "dfe2": ("outer root diameter, wheel", "mm", "221"),
    "dai1": ("inner face diameter, pinion", "mm", "222"),
    "dai2": ("inner face diameter, wheel", "mm", "222"),
    "dfi1": ("inner root diameter, pinion", "mm", "223"),
    "dfi2": ("inner root diameter, wheel", "mm", "223"),
    "txo1": ("crossing point to crown along the pinion axis", "mm", "224"),
    "txo2": ("crossing point to crown along the wheel axis", "mm", "224"),
    "txi1": ("crossing point to front crown along the pinion axis", "mm", "225"),
    "txi2": ("crossing point to front crown along the wheel axis", "mm", "225"),
    "ht1": ("pinion whole depth square to the root cone", "mm", "226"),
}


@dataclass(frozen=True)
class Blank:
    """A bevel or hypoid blank: its design and every quantity of :data:`QUANTITIES`.

    ``blank["delta1"]`` reads one; :meth:`to_pandas` gives the table (``gearpipe blank``
    prints it and writes it as Parquet).
    """

    design: BlankDesign
    values: dict

    def __getitem__(self, symbol: str) -> float:
        return self.values[symbol]

    def to_pandas(self):
        import pandas as pd

        rows = [
            {
                "symbol": s,
                "quantity": QUANTITIES[s][0],
                "value": v,
                "unit": QUANTITIES[s][1],
                "formula": QUANTITIES[s][2],
            }
            for s, v in self.values.items()
        ]
        return pd.DataFrame(rows, columns=["symbol", "quantity", "value", "unit", "formula"])


def blank(design: BlankDesign) -> Blank:
    """The blank of ``design``: its pitch cones (:func:`pitch_cones`) and the gear dimensions
    of ISO 23509 Clause 7, formulae (110)–(226)."""
    d, pc = design, pitch_cones(design)
    v = {
        "u": pc.u,
        "delta1": pc.delta1,
        "delta2": pc.delta2,
        "Rm1": pc.Rm1,
        "Rm2": pc.Rm2,
        "beta_m1": pc.beta_m1,
        "beta_m2": pc.beta_m2,
        "c_be2": pc.c_be2,
    }
    if d.method == 1:
        v["eta"] = pc.iterate
    d1, d2, b1m, b2m, Rm1, Rm2 = pc.delta1, pc.delta2, pc.beta_m1, pc.beta_m2, pc.Rm1, pc.Rm2
    a, b2, sigma, rc0 = d.offset, d.face_width, d.shaft_angle, d.cutter_radius
    dsigma = sigma - 90.0

    # 7.2 basic data
    dm1 = v["dm1"] = 2.0 * Rm1 * sind(d1)
    dm2 = v["dm2"] = 2.0 * Rm2 * sind(d2)
    zeta_m = v["zeta_m"] = asind(2.0 * a / (dm2 + dm1 * cosd(d2) / cosd(d1)))
    zeta_mp = v["zeta_mp"] = asind(sind(zeta_m) * sind(sigma) / cosd(d1))
    ap = v["ap"] = Rm2 * sind(zeta_mp)
    m_mn = v["m_mn"] = 2.0 * Rm2 * sind(d2) * cosd(b2m) / d.gear_teeth
    alpha_lim = v["alpha_lim"] = (
        _deg(limit_pressure_angle_and_radius(Rm1, Rm2, _rad(d1), _rad(d2), _rad(b1m), _rad(b2m), _rad(zeta_mp))[0])
        if a > 0
        else 0.0
    )
    a_nD = v["alpha_nD"] = d.drive_pressure_angle + d.limit_pressure_factor * alpha_lim
    a_nC = v["alpha_nC"] = d.coast_pressure_angle - d.limit_pressure_factor * alpha_lim
    v["alpha_eD"] = a_nD - alpha_lim
    v["alpha_eC"] = a_nC + alpha_lim
    Re2 = v["Re2"] = Rm2 + pc.c_be2 * b2
    Ri2 = v["Ri2"] = Re2 - b2
    if not Ri2 > 0:
        raise GearpipeError(_past_apex(d))
    de2 = v["de2"] = 2.0 * Re2 * sind(d2)
    di2 = v["di2"] = 2.0 * Ri2 * sind(d2)
    v["met2"] = de2 / d.gear_teeth
    be2 = v["be2"] = Re2 - Rm2
    bi2 = v["bi2"] = Rm2 - Ri2
    tzm2 = dm1 * sind(d2) / (2.0 * cosd(d1)) - 0.5 * cosd(zeta_m) * tand(dsigma) * (dm2 + dm1 * cosd(d2) / cosd(d1))
    tzm1 = v["tzm1"] = dm2 / 2.0 * cosd(zeta_m) * cosd(dsigma) - tzm2 * sind(dsigma)
    v["tzm2"] = tzm2
    v["tz1"] = Rm1 * cosd(d1) - tzm1
    tz2 = v["tz2"] = Rm2 * cosd(d2) - tzm2

    # 7.3 tooth depth at the mean point
    x, khap, khfp = d.profile_shift, d.addendum_factor, d.dedendum_factor
    hmw = v["hmw"] = 2.0 * m_mn * khap
    ham1 = v["ham1"] = m_mn * (khap + x)
    ham2 = v["ham2"] = m_mn * (khap - x)
    hfm1 = v["hfm1"] = m_mn * (khfp - x)
    hfm2 = v["hfm2"] = m_mn * (khfp + x)
    c = v["c"] = m_mn * (khfp - khap)
    v["hm"] = m_mn * (khap + khfp)

    # 7.4 root and face angles
    ta2, tf2 = v["theta_a2"], v["theta_f2"] = d.gear_addendum_angle, d.gear_dedendum_angle
    da2 = v["delta_a2"] = d2 + ta2
    df2 = v["delta_f2"] = d2 - tf2
    phi_R = v["phi_R"] = atand(a * tand(dsigma) * cosd(df2) / (Rm2 * cosd(tf2) - tz2 * cosd(df2)))
    phi_o = v["phi_o"] = atand(a * tand(dsigma) * cosd(da2) / (Rm2 * cosd(ta2) - tz2 * cosd(da2)))
    zeta_R = v["zeta_R"] = asind(a * cosd(phi_R) * sind(df2) / (Rm2 * cosd(tf2) - tz2 * cosd(df2))) - phi_R
    zeta_o = v["zeta_o"] = asind(a * cosd(phi_o) * sind(da2) / (Rm2 * cosd(ta2) - tz2 * cosd(da2))) - phi_o
    da1 = v["delta_a1"] = asind(sind(dsigma) * sind(df2) + cosd(dsigma) * cosd(df2) * cosd(zeta_R))
    df1 = v["delta_f1"] = asind(sind(dsigma) * sind(da2) + cosd(dsigma) * cosd(da2) * cosd(zeta_o))
    ta1 = v["theta_a1"] = da1 - d1
    tf1 = v["theta_f1"] = d1 - df1
    tzF2 = tz2 - (Rm2 * sind(ta2) - ham2 * cosd(ta2)) / sind(da2)
    tzR2 = tz2 + (Rm2 * sind(tf2) - hfm2 * cosd(tf2)) / sind(df2)
    v["tzF1"] = tzF1 = (a * sind(zeta_R) * cosd(df2) - tzR2 * sind(df2) - c) / sind(da1)
    v["tzF2"] = tzF2
    v["tzR1"] = tzR1 = (a * sind(zeta_o) * cosd(da2) - tzF2 * sind(da2) - c) / sind(df1)
    v["tzR2"] = tzR2

    # 7.5 pinion face width
    v["bp1"] = math.sqrt(Re2**2 - ap**2) - math.sqrt(Ri2**2 - ap**2)
    v["b1A"] = math.sqrt(Rm2**2 - ap**2) - math.sqrt(Ri2**2 - ap**2)
    if d.method == 0:
        b1 = b2
        be1 = pc.c_be2 * b1
        bi1 = b1 - be1
    else:
        lam = atand(sind(zeta_mp) * cosd(d2) / (pc.u * cosd(d1) + cosd(d2) * cosd(zeta_mp)))
        b_reri1 = b2 * cosd(lam) / cosd(zeta_mp - lam)
        dbx1 = hmw * sind(zeta_R) * (1.0 - 1.0 / pc.u)
        dgxe = pc.c_be2 * b_reri1 / cosd(ta1) * cosd(da1) + dbx1 - (hfm2 - c) * sind(d1)
        dgxi = (1.0 - pc.c_be2) * b_reri1 / cosd(ta1) * cosd(da1) + dbx1 + (hfm2 - c) * sind(d1)
        be1 = (dgxe + ham1 * sind(d1)) / cosd(da1) * cosd(ta1)
        bi1 = (dgxi - ham1 * sind(d1)) / (cosd(d1) - tand(ta1) * sind(d1))
        b1 = bi1 + be1
    v["b1"], v["be1"], v["bi1"] = b1, be1, bi1

    # 7.6 inner and outer spiral angles (face milling: the tooth trace is the cutter's circle)
    Re21 = v["Re21"] = math.sqrt(Rm2**2 + be1**2 + 2.0 * Rm2 * be1 * cosd(zeta_mp))
    Ri21 = v["Ri21"] = math.sqrt(Rm2**2 + bi1**2 - 2.0 * Rm2 * bi1 * cosd(zeta_mp))

    def wheel_spiral(R):
        """Spiral angle of the wheel's tooth trace (a circle of radius r_c0 through the mean
        point at β_m2) at cone distance R, formulae (183)/(184)/(193)/(194)."""
        return asind((2.0 * Rm2 * rc0 * sind(b2m) - Rm2**2 + R**2) / (2.0 * R * rc0))

    v["beta_e21"] = wheel_spiral(Re21)
    v["beta_i21"] = wheel_spiral(Ri21)
    v["zeta_ep21"] = asind(ap / Re21)
    v["zeta_ip21"] = asind(ap / Ri21)
    v["beta_e1"] = v["beta_e21"] + v["zeta_ep21"]
    v["beta_i1"] = v["beta_i21"] + v["zeta_ip21"]
    beta_e2 = v["beta_e2"] = wheel_spiral(Re2)
    v["beta_i2"] = wheel_spiral(Ri2)

    # 7.7 tooth depth at the ends of the face
    hae1 = v["hae1"] = ham1 + be1 * tand(ta1)
    hae2 = v["hae2"] = ham2 + be2 * tand(ta2)
    hfe1 = v["hfe1"] = hfm1 + be1 * tand(tf1)
    hfe2 = v["hfe2"] = hfm2 + be2 * tand(tf2)
    v["he1"], v["he2"] = hae1 + hfe1, hae2 + hfe2
    hai1 = v["hai1"] = ham1 - bi1 * tand(ta1)
    hai2 = v["hai2"] = ham2 - bi2 * tand(ta2)
    hfi1 = v["hfi1"] = hfm1 - bi1 * tand(tf1)
    hfi2 = v["hfi2"] = hfm2 - bi2 * tand(tf2)
    v["hi1"], v["hi2"] = hai1 + hfi1, hai2 + hfi2

    # 7.8 tooth thickness
    alpha_n = v["alpha_n"] = (a_nD + a_nC) / 2.0
    j = d.backlash
    allowance = {
        "outer_normal": j / (4.0 * m_mn * cosd(alpha_n)) * Rm2 * cosd(b2m) / (Re2 * cosd(beta_e2)),
        "outer_transverse": j * Rm2 * cosd(b2m) / (4.0 * m_mn * Re2),
        "mean_normal": j / (4.0 * m_mn * cosd(alpha_n)),
        "mean_transverse": j * cosd(b2m) / (4.0 * m_mn),
        "none": 0.0,
    }[d.backlash_kind]
    xsm1 = v["xsm1"] = d.thickness_modification - allowance
    xsm2 = v["xsm2"] = -d.thickness_modification - allowance
    smn1 = v["smn1"] = 0.5 * m_mn * math.pi + 2.0 * m_mn * (xsm1 + x * tand(alpha_n))
    smn2 = v["smn2"] = 0.5 * m_mn * math.pi + 2.0 * m_mn * (xsm2 - x * tand(alpha_n))
    v["smt1"] = smn1 / cosd(b1m)
    v["smt2"] = smn2 / cosd(b2m)
    dmn1 = v["dmn1"] = dm1 / ((1.0 - sind(b1m) ** 2 * cosd(alpha_n) ** 2) * cosd(d1))
    dmn2 = v["dmn2"] = dm2 / ((1.0 - sind(b2m) ** 2 * cosd(alpha_n) ** 2) * cosd(d2))
    v["smnc1"] = dmn1 * math.sin(smn1 / dmn1)  # s/d is an angle in radians
    v["smnc2"] = dmn2 * math.sin(smn2 / dmn2)
    v["hamc1"] = ham1 + 0.5 * dmn1 * cosd(d1) * (1.0 - math.cos(smn1 / dmn1))
    v["hamc2"] = ham2 + 0.5 * dmn2 * cosd(d2) * (1.0 - math.cos(smn2 / dmn2))

    # 7.9 remaining dimensions
    Re1 = v["Re1"] = Rm1 + be1
    Ri1 = v["Ri1"] = Rm1 - bi1
    de1 = v["de1"] = 2.0 * Re1 * sind(d1)
    di1 = v["di1"] = 2.0 * Ri1 * sind(d1)
    v["dae1"], v["dae2"] = de1 + 2.0 * hae1 * cosd(d1), de2 + 2.0 * hae2 * cosd(d2)
    v["dfe1"], v["dfe2"] = de1 - 2.0 * hfe1 * cosd(d1), de2 - 2.0 * hfe2 * cosd(d2)
    v["dai1"], v["dai2"] = di1 + 2.0 * hai1 * cosd(d1), di2 + 2.0 * hai2 * cosd(d2)
    v["dfi1"], v["dfi2"] = di1 - 2.0 * hfi1 * cosd(d1), di2 - 2.0 * hfi2 * cosd(d2)
    txo1 = v["txo1"] = tzm1 + be1 * cosd(d1) - hae1 * sind(d1)
    v["txo2"] = tzm2 + be2 * cosd(d2) - hae2 * sind(d2)
    v["txi1"] = tzm1 - bi1 * cosd(d1) - hai1 * sind(d1)
    v["txi2"] = tzm2 - bi2 * cosd(d2) - hai2 * sind(d2)
    v["ht1"] = (tzF1 + txo1) / cosd(da1) * sind(ta1 + tf1) - (tzR1 - tzF1) * sind(df1)

    bad = [s for s, x in v.items() if not np.isfinite(x)]
    if bad:
        raise GearpipeError(
            f"{_blame(bad[0])}: the blank has no real {bad[0]} ({QUANTITIES[bad[0]][0]}, ISO 23509 formula "
            f"{QUANTITIES[bad[0]][2]}); check the face width, the tooth taper and the cutter radius"
        )
    return Blank(design, {s: v[s] for s in QUANTITIES if s in v})


def _past_apex(d: BlankDesign) -> str:
    return (
        f"face_width: {d.face_width:g} mm reaches past the cone apex of a wheel of outer pitch diameter "
        f"{d.gear_outer_pitch_diameter:g} mm; expected at most about a third of the outer cone distance"
    )


def _blame(symbol: str) -> str:
    """The design key a quantity without a real value is most likely due to."""
    if symbol.startswith(("beta_e", "beta_i")):
        return "cutter_radius"
    if symbol.startswith(("theta", "delta_a", "delta_f", "tzF", "tzR", "phi", "zeta_R", "zeta_o", "ht1")):
        return "gear_addendum_angle"
    return "face_width"
