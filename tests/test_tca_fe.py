"""The plane-strain finite-element reference (gearpipe.tca.fe, scikit-fem).

Reference: Lamé's closed form for a thick-walled cylinder under internal pressure in plane
strain, u_r(r) = p a² / (E (b² − a²)) · [(1 + ν)(1 − 2ν) r + (1 + ν) b² / r], on a quarter of the
ring with symmetry supports; and its mesh convergence (three spacings, each half the last).
"""

import math

import numpy as np
import pytest

from gearpipe.errors import GearpipeError
from gearpipe.tca.compliance import Material
from gearpipe.tca.fe import Support, Traction, fe_tooth_compliance, plane_strain, triangulate

pytest.importorskip("skfem")  # the `fe` extra; the test extra installs it

INNER, OUTER, PRESSURE = 0.02, 0.05, 1e8  # m, m, Pa
STEEL = Material(206e9, 0.3)


def _lame(r):
    e, nu = STEEL.youngs_modulus, STEEL.poisson_ratio
    return PRESSURE * INNER**2 / (e * (OUTER**2 - INNER**2)) * ((1 + nu) * (1 - 2 * nu) * r + (1 + nu) * OUTER**2 / r)


def _quarter_ring(spacing):
    n = int(math.ceil(math.pi / 2 * OUTER / spacing * 4)) + 1  # the arcs' polygons 4 × finer than the cells
    th = np.linspace(0.0, math.pi / 2, n)
    outer = np.column_stack([OUTER * np.cos(th), OUTER * np.sin(th)])
    inner = np.column_stack([INNER * np.cos(th[::-1]), INNER * np.sin(th[::-1])])
    return np.concatenate([outer, inner])


def _radial_displacement(spacing, radii, angle=0.5):
    mesh = triangulate(_quarter_ring(spacing), spacing)
    on_bore = lambda x: np.abs(np.hypot(x[0], x[1]) - INNER) < 0.05 * spacing  # noqa: E731

    def pressure(x):
        r = np.hypot(x[0], x[1])
        return np.stack([PRESSURE * x[0] / r, PRESSURE * x[1] / r])  # −p n, n out of the body

    solution = plane_strain(
        mesh,
        STEEL,
        [Support(lambda x: np.abs(x[1]) < 1e-12, ("y",)), Support(lambda x: np.abs(x[0]) < 1e-12, ("x",))],
        [Traction(on_bore, pressure)],
    )
    points = np.column_stack([radii * math.cos(angle), radii * math.sin(angle)])
    u = solution.displacement(points)
    return u @ np.array([math.cos(angle), math.sin(angle)]), solution.nodes


def test_thick_cylinder_under_pressure_converges_to_lames_solution():
    radii = np.array([1.05 * INNER, 0.5 * (INNER + OUTER), 0.98 * OUTER])
    errors = []
    for spacing in (6e-3, 3e-3, 1.5e-3):
        u, _ = _radial_displacement(spacing, radii)
        errors.append(np.max(np.abs(u / _lame(radii) - 1)))
    assert errors[-1] < 1e-4
    assert errors[2] < errors[0] / 4  # converging (the arcs' polygons and the cells both refine)


def test_bad_input_is_refused():
    with pytest.raises(GearpipeError, match="spacing"):
        triangulate(_quarter_ring(1e-3), 0.0)
    with pytest.raises(GearpipeError, match="polygon"):
        triangulate(np.zeros((2, 2)), 1e-3)
    mesh = triangulate(_quarter_ring(5e-3), 5e-3)
    with pytest.raises(GearpipeError, match="supports"):
        plane_strain(mesh, STEEL, [], [])


# ---- the rack-generated tooth and its compliance -----------------------------------------------
from gearpipe.tca.geometry import GearPairGeometry, half_tooth, rack_fillet  # noqa: E402


@pytest.mark.parametrize(
    "teeth, shift, thicker", [(20, 0.0, 0.0), (40, 0.5, 0.0), (100, -0.3, 0.0), (30, 0.2, 0.0), (40, 0.0, 0.05)]
)
def test_rack_fillet_runs_from_the_root_circle_into_the_involute(teeth, shift, thicker):
    """References: the root radius r − m (h_f* − x) of the standard, and the involute's own half
    thickness at the form circle (the rack's straight flank ends there, where the fillet must
    meet it with no step); with a thickness modification x_sm, the normal tooth thickness at the
    reference circle m_n (π/2 + 2 x tan α_n + 2 x_sm) of ISO 23509 and the same root radius."""
    geom = GearPairGeometry(teeth, 40, 0.004, pinion_shift=shift, pinion_thickness_modification=thicker)
    r_ref = geom.reference_radii[0]
    thickness = 2 * r_ref * float(geom.half_thickness_angle(r_ref, 0))
    assert thickness == pytest.approx(0.004 * (math.pi / 2 + 2 * shift * math.tan(math.radians(20)) + 2 * thicker))
    r, theta = rack_fillet(geom, 0)
    assert r[0] == pytest.approx(geom.root_radii[0], abs=1e-8)  # m; sampled on 20001 rack positions
    rb = geom.base_radii[0]
    form = math.hypot(rb, geom.form_roll_length(0))
    assert r[-1] == pytest.approx(form, abs=1e-6)
    assert math.pi / teeth - theta[-1] == pytest.approx(float(geom.half_thickness_angle(r[-1], 0)), abs=1e-6)
    assert (np.diff(r) >= 0).all() and (theta[1:] >= theta[:-1] - 1e-12).all()  # up the fillet, towards the tooth
    rr, psi = half_tooth(geom, 0)
    assert psi[0] == pytest.approx(math.pi / teeth) and psi[-1] == 0.0
    assert rr.max() == pytest.approx(geom.tip_radii[0])


@pytest.mark.parametrize("pressure_angle, thicker", [(25.0, 0.0), (20.0, 0.1)])
def test_overlapping_rack_rounds_cut_fillets_that_meet_at_the_space_middle(pressure_angle, thicker):
    """Reference: the geometry of generation. A rack tooth so thin that its two tip rounds
    overlap (α_n = 25°, or a thickness modification of 0.1) cuts each fillet only up to the middle
    of the space, where the mirror fillet of the neighbouring tooth meets it, above the root
    circle; the fillet still meets the involute at the form circle with no step, and the tooth
    outline stays one closed curve (a tooth on a rigid base meshes)."""
    geom = GearPairGeometry(30, 40, 0.004, normal_pressure_angle=pressure_angle, pinion_thickness_modification=thicker)
    r, theta = rack_fillet(geom, 0)
    assert theta.min() >= 0.0 and theta[0] == pytest.approx(0.0, abs=2e-4)
    assert r[0] > geom.root_radii[0] + 1e-6
    form = math.hypot(geom.base_radii[0], geom.form_roll_length(0))
    assert r[-1] == pytest.approx(form, abs=1e-6)
    assert math.pi / 30 - theta[-1] == pytest.approx(float(geom.half_thickness_angle(r[-1], 0)), abs=1e-6)
    rr, psi = half_tooth(geom, 0)
    assert psi[0] == pytest.approx(math.pi / 30, abs=2e-4) and (psi <= math.pi / 30 + 1e-12).all()
    from gearpipe.tca.fe import tooth_on_rigid_base

    mesh, _ = tooth_on_rigid_base(geom, 0, 0.5e-3)
    assert mesh.t.shape[1] > 50


def test_fe_tooth_compliance_is_converged_in_the_mesh_and_the_body():
    """Mesh convergence (spacing 0.6 → 0.3 mm at the teeth) and model extent (3 → 7 teeth on
    the body) each change the compliance of a 20-tooth, 4 mm tooth by under 0.5 %; the steel
    tooth's compliance per unit face width is of the order of 1/(20 N/(mm µm))."""

    geom = GearPairGeometry(20, 40, 0.004)
    rolls = np.array([float(geom.roll_length(r, 0)) for r in (38.5e-3, 40e-3, 43e-3)])
    coarse = fe_tooth_compliance(geom, 0, rolls, 0.6e-3).compliance
    fine = fe_tooth_compliance(geom, 0, rolls, 0.3e-3).compliance
    np.testing.assert_allclose(fine, coarse, rtol=5e-3)
    wide = fe_tooth_compliance(geom, 0, rolls[1:2], 0.6e-3, teeth=7).compliance
    narrow = fe_tooth_compliance(geom, 0, rolls[1:2], 0.6e-3, teeth=3).compliance
    assert wide[0] == pytest.approx(narrow[0], rel=5e-3)
    assert 1e-11 < fine[1] < 1e-10  # m²/N
    assert (np.diff(fine) > 0).all()  # softer towards the tip


def test_cantilever_bends_as_timoshenkos_beam():
    """Reference: a cantilever of depth H and length L = 5H/3 under an end shear q (parabolic),
    Timoshenko's beam in plane strain, q L³/(3 E' I) + 1.2 q L/(G H); the built-in end of the
    elastic solution is stiffer than the beam's by a few percent at this slenderness (the FE
    gives 0.977 of it)."""
    depth, length, q = 0.006, 0.01, 1e6
    outline = np.array([[0, 0], [length, 0], [length, depth], [0, depth]])
    mesh = triangulate(outline, 0.3e-3)

    def shear(x):
        y = x[1] - depth / 2
        return np.stack([0 * y, -1.5 * q / depth * (1 - (2 * y / depth) ** 2)])

    solution = plane_strain(
        mesh, STEEL, [Support(lambda x: x[0] < 1e-12)], [Traction(lambda x: np.abs(x[0] - length) < 1e-9, shear)]
    )
    tip = -solution.displacement(np.array([[0.999 * length, depth / 2]]))[0, 1]
    e_ps, g = STEEL.plane_strain_modulus, STEEL.shear_modulus
    beam = q * length**3 / (3 * e_ps * depth**3 / 12) + 1.2 * q * length / (g * depth)
    assert 0.96 < tip / beam < 0.99


def test_the_tooth_on_a_rigid_base_is_stiffer_than_on_its_body():
    """The body's share (the foundation) is positive and the rigid-base tooth converges too."""

    geom = GearPairGeometry(20, 40, 0.004)
    rolls = np.array([float(geom.roll_length(r, 0)) for r in (38.5e-3, 40e-3, 43e-3)])
    rigid = fe_tooth_compliance(geom, 0, rolls, 0.4e-3, base="rigid").compliance
    finer = fe_tooth_compliance(geom, 0, rolls, 0.2e-3, base="rigid").compliance
    body = fe_tooth_compliance(geom, 0, rolls, 0.4e-3).compliance
    np.testing.assert_allclose(finer, rigid, rtol=2e-3)
    assert (body > 1.5 * rigid).all() and (np.diff(rigid) > 0).all()
    with pytest.raises(GearpipeError, match="base"):
        fe_tooth_compliance(geom, 0, rolls, 0.4e-3, base="clamped")
    with pytest.raises(GearpipeError, match="^reading: "):
        fe_tooth_compliance(geom, 0, rolls, 0.4e-3, reading="tip")
    # The surface reading adds the flattening under the pressure: more compliant.
    surface = fe_tooth_compliance(geom, 0, rolls, 0.4e-3, base="rigid", reading="surface").compliance
    assert (surface > rigid).all()


def test_ring_foundation_equals_the_finite_element_ring():
    # Reference: the same ring (held at its bore) under the same root tractions of a tooth
    # standing on ±ψ0 of its outer circle, by the plane-strain P2 elements of gearpipe.tca.fe on
    # a triangulated annulus: the works Q_ij = ∫ t_i·u_j ds of the compression N, shear V and
    # couple M agree with the harmonic solution (compliance.ring_root_compliance).
    from gearpipe.tca.compliance import ring_root_compliance
    from gearpipe.tca.fe import PlaneStrainBody

    a, b, psi = 0.012, 0.035, 36 * 2 * math.pi / 1600  # the base ends on vertices of the outline
    width = 2 * b * psi
    th = np.linspace(0, 2 * math.pi, 1601)[:-1]
    outer = np.column_stack([b * np.sin(th), b * np.cos(th)])  # θ from +y towards +x
    hole = np.column_stack([a * np.sin(th[::-4]), a * np.cos(th[::-4])])
    centre = np.array([0.0, b])
    mesh = triangulate(outer, 0.25e-3, holes=[hole], size=lambda p: 0.25e-3 + 0.3 * np.linalg.norm(p - centre, axis=1))
    body = PlaneStrainBody(mesh, STEEL, [Support(lambda x: np.hypot(x[0], x[1]) < a * (1 + 1e-6))])

    def angle(x):
        return np.arctan2(x[0], x[1])

    def on_base(x):
        return np.abs(angle(x)) < psi

    def radial(x, value):  # t_r e_r + t_θ e_θ in x, y
        t = angle(x)
        return value[0] * np.sin(t) + value[1] * np.cos(t), value[0] * np.cos(t) - value[1] * np.sin(t)

    loads = [
        lambda t: (-np.ones_like(t) / width, 0 * t),  # N
        lambda t: (0 * t, 1.5 * (1 - (t / psi) ** 2) / width),  # V along +θ
        lambda t: (12 * b * t / width**3, 0 * t),  # M, counter-clockwise
    ]
    solutions = []
    for load in loads:
        traction = Traction(on_base, lambda x, load=load: np.stack(radial(x, load(angle(x)))))
        solutions.append(body.solve([traction]))
    s = np.linspace(-psi, psi, 2001)
    pts = np.column_stack([b * np.sin(s), b * np.cos(s)]) * math.cos(math.pi / 1600) * (1 - 1e-7)  # inside the polygon
    q_fe = np.zeros((3, 3))
    for i, load in enumerate(loads):
        tx, ty = radial(pts.T, load(s))
        for j, sol in enumerate(solutions):
            u = sol.displacement(pts)
            q_fe[i, j] = np.trapezoid(tx * u[:, 0] + ty * u[:, 1], s) * b
    q = ring_root_compliance(a, b, psi, STEEL.youngs_modulus, STEEL.poisson_ratio)
    # The couple's entries are per (N m/m)²; compare each entry to its own scale.
    scale = np.sqrt(np.outer(np.diag(q), np.diag(q)))
    np.testing.assert_allclose(q_fe / scale, q / scale, atol=5e-3)


def test_fe_compliance_curve_interpolates_its_fe_and_is_computed_once(tmp_path, monkeypatch):
    # Reference: the FE tooth on its body solved directly between the curve's load points; the
    # cache: a second process (the memory cleared) reads the file and computes nothing, a
    # damaged file is recomputed, a changed tooth form is another curve.
    import gearpipe.tca.fe as fe
    from gearpipe.tca.geometry import GearPairGeometry

    monkeypatch.setenv("GEARPIPE_CACHE", str(tmp_path))
    monkeypatch.setattr(fe, "_CURVES", {})
    geom = GearPairGeometry(20, 50, 0.004)
    curve = fe.fe_compliance_curve(geom, 0)
    mid = (curve.roll[1:] + curve.roll[:-1]) / 2
    direct = fe.fe_tooth_compliance(geom, 0, mid, fe.CURVE_SPACING * geom.normal_module).compliance
    np.testing.assert_allclose(curve(mid), direct, rtol=3e-3)
    files = list((tmp_path / "fe").glob("*.json"))
    assert len(files) == 1

    def no_fe(*args, **kwargs):
        raise AssertionError("the cached curve was computed again")

    fe._CURVES.clear()
    monkeypatch.setattr(fe, "fe_tooth_compliance", no_fe)
    again = fe.fe_compliance_curve(geom, 0)
    np.testing.assert_array_equal(again.compliance, curve.compliance)
    monkeypatch.undo()
    monkeypatch.setenv("GEARPIPE_CACHE", str(tmp_path))
    fe._CURVES.clear()
    files[0].write_text("{not json")
    np.testing.assert_array_equal(fe.fe_compliance_curve(geom, 0).compliance, curve.compliance)
    other = fe.fe_compliance_curve(GearPairGeometry(20, 50, 0.004, pinion_shift=0.2), 0)
    assert len(list((tmp_path / "fe").glob("*.json"))) == 2
    assert not np.allclose(other.compliance, curve.compliance, rtol=1e-3, atol=0)


def test_a_wide_3d_tooth_bends_in_plane_strain_mid_face():
    # Reference: the plane-strain FE tooth (2-D, the same rigid base and pressure, read at the
    # surface): a uniform line load across a face four modules wide deflects the middle of the
    # 3-D tooth (quadratic tetrahedra, work-conjugate reading) as the 2-D slice within 1 %; its
    # free end faces (plane stress at the surface) more.
    from gearpipe.tca.fe import fe_face_influence
    from gearpipe.tca.geometry import GearPairGeometry

    geom = GearPairGeometry(20, 40, 0.004, face_width=0.016)
    roll = float(geom.roll_length(geom.reference_radii[0], 0))
    face = fe_face_influence(geom, 0, roll, 8, 2.0e-3, 8, load_half_width=1.2e-3)
    uniform = face.influence.sum(axis=1) * geom.face_width / 8  # per unit line load
    plane = fe_tooth_compliance(geom, 0, [roll], 0.4e-3, base="rigid", load_half_width=1.2e-3, reading="surface")
    assert uniform[3:5] == pytest.approx(plane.compliance[0], rel=1e-2)
    assert uniform[0] > uniform[3] and uniform[-1] > uniform[4]


def test_compliance_comparison_splits_the_analytical_tooth_and_is_drawn():
    # Reference: the FE tooth on its body is softer than on a rigid base and softer towards the
    # tip; the ring is the body's share of the FE (within the 25 % docs/tca.md §2 states near
    # the tip) and the larger part near the root, the beam terms the larger near the tip, as the
    # separate FE runs show; the figure has one panel per table.
    import matplotlib

    matplotlib.use("Agg")
    from gearpipe.tca.fe import compliance_comparison
    from gearpipe.tca.figures import compliance_comparison_figure
    from gearpipe.tca.geometry import GearPairGeometry

    table = compliance_comparison(GearPairGeometry(20, 50, 0.004), 0, points=3)
    assert (table["fe_body"] > table["fe_rigid"]).all() and (np.diff(table["fe_body"]) > 0).all()
    share = table["fe_body"] - table["fe_rigid"]
    np.testing.assert_allclose(table["ring"], share, rtol=0.25)
    assert table["ring"].iloc[0] > table["beam"].iloc[0] and table["beam"].iloc[-1] > table["ring"].iloc[-1]
    assert (table["fe_rigid"].iloc[-1] > share.iloc[-1]) and (table["fe_rigid"].iloc[0] < share.iloc[0])
    fig = compliance_comparison_figure({"a": table, "b": table})
    assert len(fig.axes) == 2
    with pytest.raises(GearpipeError, match="^tables: "):
        compliance_comparison_figure({})


@pytest.mark.parametrize("where", [0.4, 0.9])
def test_a_3d_helical_tooth_bends_as_its_normal_section_with_the_face_coupling(where):
    # Reference: the 3-D tooth (quadratic tetrahedra, coarse: 2 mm cells, 8 layers, within
    # 0.3 % of the finer meshes' stiffness, benchmarks/bench_fe_face.py) of a 30° helical gear,
    # its influence matrix work-conjugate (Maxwell–Betti: symmetric, positive definite). The
    # slice model built from the plane-strain FE tooth of the normal section under the same
    # pressure (centreline reading for the tooth, surface reading for the flattening under it)
    # gives the stiffness of a uniform approach within 5 %: with the whole contact line on the
    # flank (40 %) with or without the face coupling; where the line leaves the flank at the tip
    # (90 %) with the coupling only, independent slices being over 5 % too soft.
    from gearpipe.tca.compliance import coupling_length, face_coupling
    from gearpipe.tca.fe import _helicoid, curve_rolls, fe_face_influence, slice_model_influence
    from gearpipe.tca.geometry import GearPairGeometry

    face_width, patches, half_width = 0.024, 12, 1.2e-3
    geom = GearPairGeometry(20, 40, 0.004, face_width=face_width, helix_angle=30.0)
    span = curve_rolls(geom, 0)
    inf = fe_face_influence(
        geom, 0, span[0] + where * (span[-1] - span[0]), patches, 2.0e-3, 8, load_half_width=half_width
    )
    # The loaded curve is a straight line (a contact line of the plane of action).
    pts = _helicoid(geom, 0, inf.z, inf.roll).T
    chord = (pts[-1] - pts[0]) / np.linalg.norm(pts[-1] - pts[0])
    off = (pts - pts[0]) - np.outer((pts - pts[0]) @ chord, chord)
    assert np.abs(off).max() < 1e-12
    np.testing.assert_allclose(np.diff(inf.roll), -math.tan(geom.base_helix_angle) * np.diff(inf.z), rtol=1e-9)
    np.testing.assert_allclose(inf.influence, inf.influence.T, rtol=1e-9, atol=1e-9 * np.abs(inf.influence).max())
    assert np.linalg.eigvalsh(inf.influence).min() > 0
    k_3d = np.linalg.inv(inf.influence).sum()

    def ratio(weights):
        return np.linalg.inv(slice_model_influence(geom, 0, inf, weights, half_width, spacing=0.4e-3)).sum() / k_3d

    coupled = ratio(face_coupling(face_width, patches, coupling_length(geom, 0)))
    independent = ratio(np.eye(patches))
    assert coupled == pytest.approx(1.0, abs=0.05)
    if where == 0.4:
        assert len(inf.slices) == patches and independent == pytest.approx(1.0, abs=0.05)
    else:
        assert len(inf.slices) < patches and independent < 0.95
