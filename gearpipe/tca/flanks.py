"""Tooth flanks of a face-milled bevel or hypoid pair from its ISO 23509 blank: the gear
Formate (the cutter's surface itself), the pinion generated conjugate to it and relieved by an
ease-off, or cut by machine settings a user gives; docs/tca.md §9.

The frame of a pair (:class:`PairFrame`) is the standard's: the gear axis is z through the
gear's crossing point (the origin), the pinion axis passes through (0, a, 0) in the direction
(sin Σ, 0, cos Σ); each member's axial coordinate Z is counted from its crossing point towards
its teeth. A flank is solved on a grid of its axial section (:class:`FlankGrid`): ℓ along the
pitch generatrix from the mean point (toe negative), h across it from the pitch line (towards
the tip positive), between the root cone (raised by the blade's edge height, where the fillet
begins) and the face cone.

The gear's two cutter blades are placed by the blank (:func:`gear_tools`): the cutter circle
of radius r_c0 passes through the mean point in the pitch plane, tangent to the tooth at the
gear's spiral angle, the cutter axis square to the gear's root plane, the blades at the
generated pressure angles of the flanks and as far apart as the gear's mean normal space width.
The pinion's *conjugate* flank is the envelope of the gear's flank as the pair turns at the
ratio of its teeth (:func:`conjugate_generation`): the imaginary machine whose cradle is the gear
itself. A designed pinion flank is that flank less its ease-off (:class:`EaseOff`), or the
flank a cradle machine cuts with given settings; :func:`measured_ease_off` measures any pinion
flank against the conjugate one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from ..errors import GearpipeError
from .blank import Blank, tand
from .checks import check_fields
from .cutting import Blade, DoubleEnvelope, Generation, Roll, ToolSurface, frame_onto, moved, perpendicular_frame, unit
from .cutting import rotate as rotate_about

MM = 1e-3
#: Flank names: the drive side is the pinion's concave and the gear's convex flank, the coast
#: side the pinion's convex and the gear's concave flank (ISO 23509's convention).
FLANK_SIDES = {"drive": {"pinion": "concave", "gear": "convex"}, "coast": {"pinion": "convex", "gear": "concave"}}
#: The blade that cuts each side of a tooth.
BLADE_SIDE = {"concave": 1, "convex": -1}


@dataclass(frozen=True)
class PairFrame:
    """Axes, mean point and pitch-plane directions of a blank, in metres (module docstring)."""

    blank: Blank

    @cached_property
    def values(self) -> dict:
        return self.blank.values

    def v(self, symbol: str, length: bool = True) -> float:
        """A blank quantity, lengths in metres."""
        return self.values[symbol] * (MM if length else 1.0)

    @property
    def shaft_angle(self) -> float:
        return math.radians(self.blank.design.shaft_angle)

    @property
    def offset(self) -> float:
        return self.blank.design.offset * MM

    def axis(self, member: int):
        """(point, unit direction) of a member's axis (0 pinion, 1 gear); the point is its
        crossing point."""
        if member not in (0, 1):
            raise ValueError(f"member {member!r}: 0 (pinion) or 1 (gear)")
        if member == 1:
            return np.zeros(3), np.array([0.0, 0.0, 1.0])
        s = self.shaft_angle
        return np.array([0.0, self.offset, 0.0]), np.array([math.sin(s), 0.0, math.cos(s)])

    @cached_property
    def mean_point(self) -> np.ndarray:
        """P: at axial distances tzm1, tzm2 and radii r_m1, r_m2 from the two axes."""
        s = self.shaft_angle
        tzm1, tzm2 = self.v("tzm1"), self.v("tzm2")
        rm1, rm2 = self.v("dm1") / 2, self.v("dm2") / 2
        x = (tzm1 - tzm2 * math.cos(s)) / math.sin(s)
        y = math.sqrt(max(rm2**2 - x**2, 0.0))
        a1, d1 = self.axis(0)
        best = None
        for cand in (np.array([x, y, tzm2]), np.array([x, -y, tzm2])):
            d = cand - a1
            err = abs(np.linalg.norm(d - (d @ d1) * d1) - rm1)
            if best is None or err < best[0]:
                best = (err, cand)
        if best[0] > 1e-6 * rm1:
            raise GearpipeError(
                f"offset: the blank's mean point is not at r_m1 = {rm1:.6g} m from the pinion axis "
                f"(off by {best[0]:.3g} m)"
            )
        return best[1]

    def apex(self, member: int, cone: str = "pitch") -> np.ndarray:
        """Apex of a member's pitch, face or root cone."""
        i = member + 1
        tz = {"pitch": f"tz{i}", "face": f"tzF{i}", "root": f"tzR{i}"}[cone]
        a, d = self.axis(member)
        return a - self.v(tz) * d

    def cone_angle(self, member: int, cone: str = "pitch") -> float:
        i = member + 1
        return math.radians(self.values[{"pitch": f"delta{i}", "face": f"delta_a{i}", "root": f"delta_f{i}"}[cone]])

    def generatrix(self, member: int) -> np.ndarray:
        """Unit direction of the member's pitch-cone generatrix through P, from its apex."""
        return unit(self.mean_point - self.apex(member))

    @cached_property
    def pitch_normal(self) -> np.ndarray:
        """Unit normal of the pitch plane at P, out of the gear's pitch cone (towards the pinion)."""
        a, d = self.axis(1)
        p = self.mean_point
        radial = unit(p - a - ((p - a) @ d) * d)
        g = self.generatrix(1)
        n = unit(radial - (radial @ g) * g)
        return n

    @cached_property
    def tooth_direction(self) -> np.ndarray:
        """Unit tangent of the teeth at P in the pitch plane, from toe to heel: at β_m2 to the
        gear's generatrix and β_m1 to the pinion's (of its two hands, the one that fits both)."""
        g1, g2 = self.generatrix(0), self.generatrix(1)
        b1, b2 = math.radians(self.values["beta_m1"]), math.radians(self.values["beta_m2"])
        side = np.cross(self.pitch_normal, g2)
        best = None
        for hand in (1.0, -1.0):
            t = math.cos(b2) * g2 + hand * math.sin(b2) * side
            err = abs(math.acos(float(np.clip(t @ g1, -1, 1))) - b1)
            if best is None or err < best[0]:
                best = (err, t)
        return best[1]

    def rotation_senses(self) -> tuple[np.ndarray, np.ndarray]:
        """Axis directions about which pinion and gear turn positively together (the pinion
        about its axis direction): their pitch surfaces move the same way at P."""
        a1, d1 = self.axis(0)
        a2, d2 = self.axis(1)
        p = self.mean_point
        s2 = np.sign(np.cross(d1, p - a1) @ np.cross(d2, p - a2))
        return d1, s2 * d2


def drive_senses(frame: PairFrame, gear_tool: ToolSurface, gear_side: str) -> tuple[np.ndarray, np.ndarray]:
    """Axis directions of pinion and gear turning in the drive sense, in which the pinion's
    concave flank faces its motion (it pushes the gear's convex flank): from the gear tool of
    one side (its ``gear_side``, concave or convex) at the point nearest the mean point."""
    if gear_side not in BLADE_SIDE:
        raise ValueError(f"gear_side {gear_side!r}: concave or convex")
    k1, k2 = frame.rotation_senses()
    a1, _ = frame.axis(0)
    gen = formate_generation(frame, gear_tool)
    u, theta = gen.first_guess(frame.mean_point)
    x, n = gear_tool.point(np.array([u]), np.array([theta]))
    # The pinion flank touching the gear's has the opposite normal; the concave one faces the motion.
    s = np.sign(np.cross(k1, x[0] - a1) @ -n[0]) * (1.0 if gear_side == "convex" else -1.0)
    return s * k1, s * k2


@dataclass(frozen=True)
class CutterChoice:
    """The cutter of the gear, as far as the blank leaves it open.

    Attributes
    ----------
    edge_radius : float
        ρ_f of both blades [m] (0: a sharp tip).
    """

    edge_radius: float = 0.0

    def __post_init__(self):
        check_fields(self)
        if self.edge_radius < 0:
            raise GearpipeError(f"edge_radius: {self.edge_radius:g} m is negative")


def gear_tools(frame: PairFrame, cutter: CutterChoice = CutterChoice()) -> dict[str, ToolSurface]:
    """The gear's cutter blades placed by the blank, as the tool surfaces of its concave and
    convex flanks (module docstring). The blade angle of each flank is its generated normal
    pressure angle (drive: α_nD on the convex flank, coast: α_nC on the concave flank)."""
    p, n_pp, t = frame.mean_point, frame.pitch_normal, frame.tooth_direction
    rc0 = frame.blank.design.cutter_radius * MM
    nu = unit(np.cross(n_pp, t))
    if nu @ frame.generatrix(1) > 0:  # the centre on the side that makes β grow from toe to heel
        nu = -nu
    centre_pitch = p + rc0 * nu
    # Root plane: tangent to the gear's root cone along its generatrix in P's axial plane.
    a2, d2 = frame.axis(1)
    radial = unit(p - a2 - ((p - a2) @ d2) * d2)
    df2 = frame.cone_angle(1, "root")
    root_normal = math.cos(df2) * radial - math.sin(df2) * d2  # out of the gear body
    root_point = frame.apex(1, "root")
    depth = (p - root_point) @ root_normal  # P above the root plane
    axis = -root_normal  # from the cutter head towards the gear
    centre = centre_pitch - ((centre_pitch - root_point) @ root_normal) * root_normal
    space = math.pi * frame.v("m_mn") - frame.v("smn2")  # mean normal space width of the gear
    if not space > 0:
        raise GearpipeError(f"thickness_factor: the gear's mean normal space width is {space:.3g} m, not positive")
    tools = {}
    for flank, sides in FLANK_SIDES.items():
        side = BLADE_SIDE[sides["gear"]]
        alpha = frame.values["alpha_nD" if flank == "drive" else "alpha_nC"]
        point = rc0 + side * (space / 2 - depth * tand(alpha))
        if not point > 0:
            raise GearpipeError(f"cutter_radius: {rc0:g} m leaves the {flank} blade no point radius ({point:.3g} m)")
        blade = Blade(point, alpha, side, edge_radius=cutter.edge_radius)
        tools[sides["gear"]] = ToolSurface(blade, tuple(centre), tuple(axis))
    return tools


def formate_generation(frame: PairFrame, tool: ToolSurface) -> Generation:
    """The gear flank a tool surface cuts without roll (Formate), in the pair frame."""
    a, d = frame.axis(1)
    return Generation(tool, tuple(a), tuple(d))


def generated_generation(frame: PairFrame, tool: ToolSurface) -> Generation:
    """The gear flank a tool surface cuts by rolling (a generated gear): the cutter placed as for
    a Formate gear, on a cradle whose axis is the cutter's, through the gear's root apex (a
    generating crown gear on the gear's root plane: machine root angle δ_f2, no blank offset),
    and the ratio of roll for which the cutter's point nearest P is cut at cradle angle 0 (the
    equation of meshing there): the generated flank touches the Formate one at that point."""
    a2, d2 = frame.axis(1)
    pc, kc = frame.apex(1, "root"), unit(tool.axis)
    formate = formate_generation(frame, tool)
    x, n = formate.points(formate.first_guess(frame.mean_point)[None, :])
    x, n = x[0], n[0]
    ratio = (n @ np.cross(kc, x - pc)) / (n @ np.cross(d2, x - a2))
    # A negative ratio turns the cradle the other way (not the work's axis: its direction is
    # the sense of the gear's axial coordinate).
    cradle = kc if ratio > 0 else -kc
    return Generation(tool, tuple(a2), tuple(d2), tuple(pc), tuple(cradle), Roll(abs(float(ratio))))


def conjugate_generation(frame: PairFrame, gear: Generation, roll: Roll | None = None):
    """The pinion flank conjugate to a Formate gear flank: the envelope of the gear's flank as
    the gear turns about its axis and the pinion about its own at ω1/ω2 = z2/z1 (or ``roll``,
    which makes the pinion other than conjugate). The gear's flank is the tool surface of a
    cutter facing the other way (:meth:`~gearpipe.tca.cutting.ToolSurface.flipped`, its tip at
    the pinion's root, the blade of the other side); the pair frame is the machine frame and
    the cradle is the gear: a machine with a tilted cutter (by 90° − δ_f2 at Σ = 90°), whose
    settings :meth:`~gearpipe.tca.cutting.MachineSettings.of` reports. The pinion conjugate to a
    generated gear is the envelope of the gear's generated flank in the same motion
    (:class:`~gearpipe.tca.cutting.DoubleEnvelope`): no cutter cuts it, and it has no settings."""
    k1, k2 = frame.rotation_senses()
    a1, _ = frame.axis(0)
    a2, _ = frame.axis(1)
    design = frame.blank.design
    if gear.generated:  # the gear's flank is no tool surface: the envelope of its envelope
        ratio = roll or Roll(design.gear_teeth / design.pinion_teeth)
        return DoubleEnvelope(gear, tuple(a1), tuple(k1), tuple(a2), tuple(k2), ratio)
    return Generation(
        gear.tool.flipped(frame.v("hfm1") + frame.v("hfm2")),
        tuple(a1),
        tuple(k1),
        cradle_point=tuple(a2),
        cradle_axis=tuple(k2),
        roll=roll or Roll(design.gear_teeth / design.pinion_teeth),
    )


@dataclass(frozen=True)
class EaseOff:
    """An ease-off: material taken off the conjugate pinion flank along its normal [m], as a
    quadratic over the flank: with ξ = 2ℓ/b (−1 at the toe, +1 at the heel, b the gear's face
    width) and η = 2(h − h_0)/h_w (−1 at the bottom, +1 at the top of the working depth h_w
    about its middle h_0),

        E = lengthwise·ξ² + profile·η² + bias·ξη + pressure·η + spiral·ξ.

    Attributes
    ----------
    lengthwise, profile : float
        Crowning at the ends of the face and of the working depth [m] (≥ 0 localise the contact).
    bias : float
        Diagonal relief [m]: positive removes toe-top and heel-bottom.
    pressure, spiral : float
        Pressure- and spiral-angle corrections as their relief at the top and the heel [m].
    """

    lengthwise: float = 0.0
    profile: float = 0.0
    bias: float = 0.0
    pressure: float = 0.0
    spiral: float = 0.0

    def __post_init__(self):
        check_fields(self)

    def __call__(self, xi, eta):
        return (
            self.lengthwise * xi**2
            + self.profile * eta**2
            + self.bias * xi * eta
            + self.pressure * eta
            + self.spiral * xi
        )


@dataclass(frozen=True)
class FlankGrid:
    """A grid over a member's axial section: ``ell`` [m] along the pitch generatrix from the
    mean point, ``h`` [m] square to it, each of shape (n_ell, n_h), and their (Z, R)."""

    member: int
    ell: np.ndarray
    h: np.ndarray
    z: np.ndarray
    r: np.ndarray


def axial_section(frame: PairFrame, member: int, ell, h):
    """(Z, R) of the points (ℓ, h) of a member's axial section."""
    i = member + 1
    delta = frame.cone_angle(member)
    cone = frame.v(f"Rm{i}") + np.asarray(ell, float)
    z = -frame.v(f"tz{i}") + cone * math.cos(delta) - np.asarray(h, float) * math.sin(delta)
    r = cone * math.sin(delta) + np.asarray(h, float) * math.cos(delta)
    return z, r


def section_coordinates(frame: PairFrame, member: int, z, r):
    """(ℓ, h) of axial-section points (Z, R): the inverse of :func:`axial_section`."""
    i = member + 1
    delta = frame.cone_angle(member)
    zz = np.asarray(z, float) + frame.v(f"tz{i}")
    ell = zz * math.cos(delta) + np.asarray(r, float) * math.sin(delta) - frame.v(f"Rm{i}")
    h = -zz * math.sin(delta) + np.asarray(r, float) * math.cos(delta)
    return ell, h


def section_limits(frame: PairFrame, member: int, ell, edge_height: float = 0.0, margin: float = 0.05):
    """Lowest and highest h of the active flank at ℓ, with the standard's linear tooth taper:
    the face cone at the top; at the bottom the root cone raised by the blade's edge height
    (below it the edge arc cuts the fillet), or the reach of the mate's tip lowered by
    ``margin`` of the mate's addendum, whichever is higher (the flank below is never in
    contact)."""
    i = member + 1
    ell = np.asarray(ell, float)
    top = frame.v(f"ham{i}") + ell * tand(frame.values[f"theta_a{i}"])
    root = root_height(frame, member, ell) + edge_height
    mate = 2 - member
    reach = -(1 + margin) * (frame.v(f"ham{mate}") + ell * tand(frame.values[f"theta_a{mate}"]))
    return np.maximum(root, reach), top


def root_height(frame: PairFrame, member: int, ell) -> np.ndarray:
    """h [m] of the member's root cone at ℓ (the standard's linear tooth taper)."""
    i = member + 1
    return -(frame.v(f"hfm{i}") + np.asarray(ell, float) * tand(frame.values[f"theta_f{i}"]))


def axial_angle(frame: PairFrame, member: int, x) -> np.ndarray:
    """The angle [rad] of body-frame points ``x`` (..., 3) about the member's axis, from the first
    vector of :func:`~gearpipe.tca.cutting.perpendicular_frame` of the axis."""
    a, k = frame.axis(member)
    e1, e2 = perpendicular_frame(k)
    d = np.asarray(x, float) - a
    return np.arctan2(d @ e2, d @ e1)


def face_limits(frame: PairFrame, member: int) -> tuple[float, float]:
    """(toe, heel) ℓ of a member's face: −b_i, +b_e."""
    i = member + 1
    return -frame.v(f"bi{i}"), frame.v(f"be{i}")


def flank_grid(frame: PairFrame, member: int, n_ell: int, n_h: int, edge_height: float = 0.0) -> FlankGrid:
    toe, heel = face_limits(frame, member)
    ell = np.linspace(toe, heel, n_ell)
    bottom, top = section_limits(frame, member, ell, edge_height)
    s = np.linspace(0.0, 1.0, n_h)
    ell2 = np.repeat(ell[:, None], n_h, axis=1)
    h2 = bottom[:, None] + (top - bottom)[:, None] * s[None, :]
    z, r = axial_section(frame, member, ell2, h2)
    return FlankGrid(member, ell2, h2, z, r)


@dataclass(frozen=True)
class Flank:
    """One member's flank solved on a grid.

    Attributes
    ----------
    generation : Generation
        How it is cut (its body frame is the pair frame at rotation 0).
    grid : FlankGrid
    parameters : ndarray (n_ell, n_h, k)
        (u, θ[, ψ_c]) of each point; NaN where the envelope has no point (beyond its edge of
        regression, e.g. below the reach of a generating gear's tip).
    position, normal : ndarray (n_ell, n_h, 3)
        Points and unit normals out of the member's material (NaN as the parameters).
    """

    member: int
    side: str
    generation: Generation
    grid: FlankGrid
    parameters: np.ndarray = field(repr=False)
    position: np.ndarray = field(repr=False)
    normal: np.ndarray = field(repr=False)

    @property
    def solved(self) -> np.ndarray:
        """Nodes where the flank has a point."""
        return np.isfinite(self.position).all(axis=-1)


#: Least share of a flank grid's nodes that must have an envelope point.
MIN_SOLVED = 0.5


def solve_flank(frame: PairFrame, gen: Generation, grid: FlankGrid, side: str, what: str = "machine settings") -> Flank:
    """The flank points of ``gen`` at the nodes of ``grid``, by continuation from the grid's
    middle: the middle column along h first, node by node, then column by column outwards,
    each from its neighbour's solution. Nodes without an envelope point are NaN; raise, naming
    ``what`` made the flank (``machine settings``, ``blank``), if the middle node or more than
    half the nodes have none."""
    n_ell, n_h = grid.ell.shape
    k = gen.n_parameters
    x = np.full((n_ell, n_h, k), np.nan)
    mid_l, mid_h = n_ell // 2, n_h // 2
    guess = gen.first_guess(frame.mean_point)
    # The middle column, outwards from its middle node.
    for order in (range(mid_h, n_h), range(mid_h, -1, -1)):
        g = guess
        for j in order:
            sol = gen.solve_axial(grid.z[mid_l, j : j + 1], grid.r[mid_l, j : j + 1], g[None, :])[0]
            if np.isnan(sol).any():
                sol = gen.solve_axial(grid.z[mid_l, j : j + 1], grid.r[mid_l, j : j + 1], guess[None, :])[0]
            x[mid_l, j] = sol
            g = sol if not np.isnan(sol).any() else g
    for order in (range(mid_l + 1, n_ell), range(mid_l - 1, -1, -1)):
        for i in order:
            prev = i - 1 if i > mid_l else i + 1
            g = x[prev].copy()
            bad = np.isnan(g).any(axis=1)
            g[bad] = x[mid_l][bad]
            x[i] = gen.solve_axial(grid.z[i], grid.r[i], g)
    solved = ~np.isnan(x).any(axis=2)
    if not solved[mid_l, mid_h] or solved.mean() < MIN_SOLVED:
        member = ("pinion", "gear")[grid.member]
        raise GearpipeError(
            f"{what}: the {member}'s {side} flank has envelope points at only {solved.mean():.0%} of its "
            f"axial section{'' if solved[mid_l, mid_h] else ', not at the mean point'} (the tool does not reach "
            "there or the equation of meshing has no solution); check the settings against the blank"
        )
    pos, n = gen.points(x.reshape(-1, k))
    return Flank(grid.member, side, gen, grid, x, pos.reshape(n_ell, n_h, 3), n.reshape(n_ell, n_h, 3))


def nearest_parameters(flank: Flank, ell, h) -> np.ndarray:
    """Parameters of the solved grid node nearest each section point (a start for Newton)."""
    ok = flank.solved
    nodes = np.stack([flank.grid.ell[ok], flank.grid.h[ok]], axis=1)
    pts = np.stack([np.ravel(ell), np.ravel(h)], axis=1)
    d = ((pts[:, None, :] - nodes[None, :, :]) ** 2).sum(axis=2)
    return flank.parameters[ok][np.argmin(d, axis=1)]


def flank_points(frame: PairFrame, flank: Flank, ell, h, guess=None):
    """Exact points, unit normals and parameters of a flank at section points (ℓ, h)."""
    ell, h = np.ravel(ell), np.ravel(h)
    z, r = axial_section(frame, flank.member, ell, h)
    x = flank.generation.solve_axial(z, r, nearest_parameters(flank, ell, h) if guess is None else guess)
    pos, n = flank.generation.points(x)
    return pos, n, x


@dataclass(frozen=True)
class Curvature:
    """Principal curvatures of a flank at points (arrays over the points).

    ``kappa`` (n, 2) [1/m], positive where the flank is convex (it bends away from its outward
    normal), the smaller first; ``directions`` (n, 2, 3) their unit tangents."""

    kappa: np.ndarray
    directions: np.ndarray


def principal_curvatures(frame: PairFrame, flank: Flank, ell, h, step: float = 2e-5) -> Curvature:
    """Principal curvatures of a flank at section points, by Weingarten's equations: the
    second fundamental form II_ij = x_i · n_j from central differences (step [m] in ℓ and h)
    of the exact points and normals, and the eigenvectors of I⁻¹ II."""
    ell, h = np.ravel(ell), np.ravel(h)
    guess = nearest_parameters(flank, ell, h)
    d = {}
    for key, (de, dh) in {"l+": (step, 0), "l-": (-step, 0), "h+": (0, step), "h-": (0, -step)}.items():
        d[key] = flank_points(frame, flank, ell + de, h + dh, guess)[:2]
    xl = (d["l+"][0] - d["l-"][0]) / (2 * step)
    xh = (d["h+"][0] - d["h-"][0]) / (2 * step)
    nl = (d["l+"][1] - d["l-"][1]) / (2 * step)
    nh = (d["h+"][1] - d["h-"][1]) / (2 * step)
    dot = lambda a, b: np.einsum("ij,ij->i", a, b)  # noqa: E731
    first = np.stack([np.stack([dot(xl, xl), dot(xl, xh)], -1), np.stack([dot(xh, xl), dot(xh, xh)], -1)], -2)
    m = (dot(xl, nh) + dot(xh, nl)) / 2
    second = np.stack([np.stack([dot(xl, nl), m], -1), np.stack([m, dot(xh, nh)], -1)], -2)
    shape = np.linalg.solve(first, second)
    kappa, vec = np.linalg.eig(shape)
    kappa, vec = kappa.real, vec.real
    order = np.argsort(kappa, axis=1)
    kappa = np.take_along_axis(kappa, order, axis=1)
    vec = np.take_along_axis(vec, order[:, None, :], axis=2)
    directions = unit(vec[:, 0, :, None] * xl[:, None, :] + vec[:, 1, :, None] * xh[:, None, :])
    return Curvature(kappa, directions)


def placed_generation(frame: PairFrame, member: int, machine: Generation, phase: float = 0.0) -> Generation:
    """A generation given in its machine frame, moved so that the work is the member on its
    axis in the pair frame (the work's reference point onto the member's crossing point, its
    axis onto the member's axis in the sense it turns), turned by ``phase`` [rad] about it."""
    a = frame.axis(member)[0]
    k = frame.rotation_senses()[member]
    R, t = frame_onto(machine.work_point, machine.work_axis, a, k, phase)
    return moved(machine, R, t)


def machine_generation(frame: PairFrame, member: int, machine: Generation, reference: Flank) -> Generation:
    """:func:`placed_generation` turned about the member's axis so that the flank passes
    through the point of ``reference`` (a flank of the same member and side) at the middle
    of its grid: the tooth of the settings in the place of the reference tooth."""
    gen = placed_generation(frame, member, machine)
    n_ell, n_h = reference.grid.ell.shape
    i, j = n_ell // 2, n_h // 2
    target = reference.position[i, j]
    z, r = reference.grid.z[i, j : j + 1], reference.grid.r[i, j : j + 1]
    guess = gen.first_guess(frame.mean_point)
    x = gen.solve_axial(z, r, guess[None, :])
    if np.isnan(x).any():
        raise GearpipeError(
            f"machine settings: the {('pinion', 'gear')[member]}'s flank of these settings has no point at the mean "
            "section (its tool does not reach the blank's tooth there); check radial, cradle_angle and the blade"
        )
    point, normal = (v[0] for v in gen.points(x))
    a = frame.axis(member)[0]
    k = frame.rotation_senses()[member]
    v0, v1 = point - a, target - a
    v0, v1 = v0 - (v0 @ k) * k, v1 - (v1 @ k) * k
    phase = math.atan2(k @ np.cross(v0, v1), v0 @ v1)
    turned = placed_generation(frame, member, machine, phase)
    # The same side of the tooth: turned about the axis, the normal must agree with the reference's.
    if rotate_about(normal, k, phase) @ reference.normal[i, j] <= 0:
        raise GearpipeError(
            f"machine settings: the {('pinion', 'gear')[member]}'s {reference.side} flank of these settings faces the "
            "other way at the mean section (the blade of the other side, or the far side of the cutter circle); "
            "check cradle_angle, radial and the blade"
        )
    return turned


def measured_ease_off(conjugate: Flank, actual: Flank) -> np.ndarray:
    """Ease-off of ``actual`` against ``conjugate`` at the conjugate's nodes [m]: how far the
    actual flank lies inside the conjugate one along its normal (positive: material off)."""
    ok = conjugate.solved
    x, n = conjugate.position[ok], conjugate.normal[ok]
    near = nearest_parameters(actual, conjugate.grid.ell[ok], conjugate.grid.h[ok])  # the same axial section
    guess = np.concatenate([near, np.zeros((len(x), 1))], axis=1)
    sol = actual.generation.solve_ray(x, n, guess)
    out = np.full(conjugate.grid.ell.shape, np.nan)
    out[ok] = -sol[:, -1]
    return out


def local_cos_spiral(frame: PairFrame, flank: Flank, ell, h, step: float = 1e-4) -> np.ndarray:
    """The cosine of the local spiral angle at section points (ℓ, h) of a flank: the sine of the
    angle between its tangent along the face (central differences of ``step`` [m]) and the
    circumferential direction about the member's axis at the point. An arc about the axis across
    the tooth times it is the tooth's normal thickness."""
    a, k = frame.axis(flank.member)
    ell, h = np.ravel(ell), np.ravel(h)
    x, _, _ = flank_points(frame, flank, ell, h)
    tangent = unit(flank_points(frame, flank, ell + step, h)[0] - flank_points(frame, flank, ell - step, h)[0])
    return np.linalg.norm(np.cross(tangent, unit(np.cross(k, x - a))), axis=1)


def tooth_thickness(frame: PairFrame, concave: Flank, convex: Flank, step: float = 1e-4) -> dict:
    """Normal tooth thickness [m] of a pinion tooth between its ``concave`` and ``convex`` flank
    (the same grid: from toe to heel, the pitch line h = 0 and the top row): the arc round the
    pinion axis between the two flanks times the cosine of the local spiral angle: the mean over
    the two flanks of the sine of the angle between the flank's tangent along the face (central
    differences of ``step`` [m]) and the circumferential direction at its own point.

    The tooth lies on the side of each flank opposite to its outward normal, so the arc runs
    from the concave flank against its normal's turning direction.

    Returns
    -------
    dict
        ``ell`` [m] of the grid's columns, ``pitch`` and ``tip`` thickness [m] (negative where the
        flanks have crossed, NaN where a flank has no point there).
    """
    a, k = frame.axis(0)
    ell = concave.grid.ell[:, 0]
    out = {"ell": ell}
    for name, h in (("pitch", np.zeros(len(ell))), ("tip", concave.grid.h[:, -1])):
        x_c, n_c, _ = flank_points(frame, concave, ell, h)
        x_v, _, _ = flank_points(frame, convex, ell, h)
        cos_spiral = (
            local_cos_spiral(frame, concave, ell, h, step) + local_cos_spiral(frame, convex, ell, h, step)
        ) / 2
        d_c = x_c - a
        radius = np.linalg.norm(d_c - (d_c @ k)[:, None] * k, axis=1)
        turning = np.sign(np.einsum("ij,ij->i", n_c, np.cross(k, d_c)))
        # From the concave flank into the tooth, signed: negative where the flanks have crossed.
        turn = axial_angle(frame, 0, x_v) - axial_angle(frame, 0, x_c)
        arc = np.remainder(-turning * turn + math.pi, 2 * math.pi) - math.pi
        out[name] = arc * radius * cos_spiral
    return out


def undercut_depth(frame: PairFrame, pinion: Flank, gear: Flank, steps: int = 14) -> tuple[float, float]:
    """How far below the gear's face cone the envelope of a conjugate pinion flank ends: the
    part of the gear's flank, near its tip, that has no conjugate pinion flank (the pinion is
    undercut there, or the gear's tip interferes with its root).

    In each grid column whose lowest nodes have no envelope point, the edge is found by
    bisection in h between the last node without and the first with one (``steps`` halvings);
    its generating point is a point of the gear's flank (the generating surface of the
    conjugate's machine), whose height below the gear's face cone is measured in the gear's
    axial section.

    Returns
    -------
    depth, ell : float
        The largest such depth [m] (0 if the edge lies above the gear's tip everywhere) and the
        gear's ℓ [m] where it is.
    """
    gen = pinion.generation
    cols = np.flatnonzero(~pinion.solved[:, 0] & pinion.solved.any(axis=1))
    if not len(cols):
        return 0.0, 0.0
    first = np.argmax(pinion.solved[cols], axis=1)  # the lowest solved node of each column
    ell = pinion.grid.ell[cols, 0]
    lo, hi = pinion.grid.h[cols, first - 1], pinion.grid.h[cols, first]
    guess = pinion.parameters[cols, first]
    for _ in range(steps):
        mid = (lo + hi) / 2
        z, r = axial_section(frame, 0, ell, mid)
        x = gen.solve_axial(z, r, guess)
        solved = np.isfinite(x).all(axis=1)
        hi = np.where(solved, mid, hi)
        lo = np.where(solved, lo, mid)
        guess = np.where(solved[:, None], x, guess)
    point = gen.generating_point(guess)  # on the gear's flank, in its body
    z, r = gear.generation.axial(point)
    ell_g, h_g = section_coordinates(frame, 1, z, r)
    _, top = section_limits(frame, 1, ell_g)
    below = top - h_g
    worst = int(np.argmax(below))
    return max(float(below[worst]), 0.0), float(ell_g[worst])
