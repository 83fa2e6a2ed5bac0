"""Speed of gearpipe's loaded tooth contact analysis, same process.

Prints, for one load case of a 20/40 spur pair (module 3 mm, b = 20 mm, 300 N/mm) on 64 roll
angles with 60 face slices (about 100 cells in contact per roll angle):
  1. the time of `loaded_contact` (median of 5 runs; target < 2 s on one core);
  2. the time of the obvious alternative: a bracketed root search (brentq) on the pinion
     rotation φ with an NNLS solve of the contact problem at every trial φ, inside the same
     Hertz fixed-point iteration, and the ratio of the two; and that both give the same loads.

Run:  python benchmarks/bench_tca.py          (about half a minute)
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import brentq
from timing import median_time

from gearpipe.tca import load_distribution as ld
from gearpipe.tca.geometry import GearPairGeometry
from gearpipe.tca.load_distribution import LoadCase, SolverOptions, loaded_contact


def solve_by_root_search(C_tooth, hertz, gap, arm, blocks, torque, options):
    """The alternative: φ by brentq on the torque of the NNLS loads, for each Hertz update."""
    f = np.full(len(gap), torque / arm.sum())
    for iteration in range(1, options.max_iterations + 1):
        C = C_tooth + np.diag(hertz(f))

        def loads(phi):
            out = np.zeros(len(gap))
            for b in blocks:
                out[b] = ld._lcp(C[np.ix_(b, b)], phi * arm[b] - gap[b])
            return out

        first = float(np.min(gap / arm))
        hi = first + 1e-6
        while arm @ loads(hi) < torque:
            hi = first + 2 * (hi - first)
        phi = brentq(lambda p: arm @ loads(p) - torque, first, hi, xtol=1e-18, rtol=1e-13)
        f_new = loads(phi)
        change = np.max(np.abs(f_new - f)) / np.max(f_new)
        f = f_new
        if change < options.rtol:
            return f, phi, iteration
    raise RuntimeError("no convergence")


def main():
    geom = GearPairGeometry(20, 40, 3e-3, face_width=20e-3)
    case = LoadCase(300e3 * geom.face_width * geom.base_radii[0])
    solver = SolverOptions(roll_angles=64, face_cells=60)
    result = loaded_contact(geom, case, solver=solver)
    cells = result.cells
    per_angle = cells[cells["f"] > 0].groupby("roll_angle").size()
    t_gp = median_time(lambda: loaded_contact(geom, case, solver=solver))
    print(
        f"gearpipe loaded_contact: {solver.roll_angles} roll angles, {per_angle.mean():.0f} cells in contact per roll "
        f"angle (min {per_angle.min()}, max {per_angle.max()}): {t_gp:.3f} s (median of 5; target < 2 s)"
    )
    original = ld.solve_roll_angle
    try:
        ld.solve_roll_angle = solve_by_root_search
        alt = loaded_contact(geom, case, solver=solver)
        t_alt = median_time(lambda: loaded_contact(geom, case, solver=solver), repeat=3)
    finally:
        ld.solve_roll_angle = original
    err = np.max(np.abs(alt.cells["f"] - cells["f"])) / cells["f"].max()
    print(
        f"brentq on the rotation with NNLS per trial: {t_alt:.3f} s (median of 3); ratio {t_alt / t_gp:.1f}x; "
        f"largest load difference {err:.1e} of the largest load"
    )


if __name__ == "__main__":
    main()
