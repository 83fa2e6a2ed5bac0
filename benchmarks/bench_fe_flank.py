"""The slice model of the flank contact analysis against a 3-D finite-element tooth between the
real flanks of a face-milled pair (docs/tca.md §2).

ISO 23509 Annex F sample 1 (spiral bevel 14/39) and sample 2 (hypoid 13/42), each member's
drive-side tooth: the contact line of the unloaded contact analysis (21 face slices, 16 roll
angles; the tooth pair and roll angle with the most cells), one patch per cell, each loaded in
turn by a Hertzian pressure of half-width 0.5 m_mn. `fe_flank.fe_flank_influence` gives their
work-conjugate influence matrix F by quadratic tetrahedra (the tooth built in at its root cone);
`fe_flank.flank_slice_influence` gives the slice model's for the same patches, as the loaded
contact analysis builds it (the side's virtual cylindrical gear in its normal section at each
cell's taper-scaled height, plane-strain FE on the same rigid base; slices independent or
coupled). Printed: the stiffness 1ᵀF⁻¹1 of a uniform approach of the loaded patches, slice model
over 3-D; the ratio of the diagonal entries; the virtual tooth's normal thickness at its
reference circle beside the blank's mean normal thickness; then one case on three meshes (the
3-D reference's convergence) and the wall time of each solve.

Run:  python benchmarks/bench_fe_flank.py        (about 6 minutes, 1.5 GB)
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "data"))
from iso23509_annex_f import SAMPLE_1, SAMPLE_2  # noqa: E402 (the standard's samples, tests/data)

from gearpipe.tca import fe_flank  # noqa: E402
from gearpipe.tca.blank import BlankDesign  # noqa: E402
from gearpipe.tca.face_milled import FaceMilledDesign  # noqa: E402
from gearpipe.tca.flank_contact import virtual_pair  # noqa: E402

CELLS = (24, 12, 6)
MEMBERS = ("pinion", "gear")


def design(sample):
    return FaceMilledDesign(BlankDesign.from_depth_factors(**sample["design"]), face_cells=21, profile_points=9)


def compare(d, member, cells=CELLS):
    half = 0.5 * d.frame.v("m_mn")
    start = time.perf_counter()
    face = fe_flank.fe_flank_influence(d, "drive", member, cells, load_half_width=half)
    seconds = time.perf_counter() - start
    k3 = np.linalg.inv(face.influence).sum()
    models = {c: fe_flank.flank_slice_influence(d, "drive", member, face, c, half) for c in (False, True)}
    ratios = {c: np.linalg.inv(m).sum() / k3 for c, m in models.items()}
    diagonal = np.diag(models[True]) / np.diag(face.influence)
    return face, k3, ratios, diagonal, seconds


def thicknesses(d, member):
    section = virtual_pair(d.frame, "drive").normal_section()
    r = section.reference_radii[member]
    virtual = 2 * r * float(section.half_thickness_angle(r, member))
    return virtual, d.frame.v(f"smn{member + 1}")


def main():
    print(
        "| pair | member | patches | independent / 3-D | coupled / 3-D | diagonal, coupled / 3-D | "
        "virtual / blank normal thickness | 3-D solve [s] |"
    )
    print("|---|---|---|---|---|---|---|---|")
    for label, sample in (("spiral bevel 14/39", SAMPLE_1), ("hypoid 13/42", SAMPLE_2)):
        d = design(sample)
        for member in (0, 1):
            face, _, r, diagonal, seconds = compare(d, member)
            virtual, blank = thicknesses(d, member)
            print(
                f"| {label} | {MEMBERS[member]} | {len(face.slices)} | {r[False]:.3f} | {r[True]:.3f} | "
                f"{diagonal.min():.2f}–{diagonal.max():.2f} | {virtual * 1e3:.2f} / {blank * 1e3:.2f} mm | "
                f"{seconds:.0f} |"
            )
    print("\nconvergence, hypoid 13/42 pinion:")
    d = design(SAMPLE_2)
    for cells in ((16, 8, 4), (24, 12, 6), (32, 16, 6)):
        face, k3, r, _, seconds = compare(d, 0, cells)
        print(
            f"  cells {cells}: {face.nodes} vertices, 3-D stiffness {k3:.4e} N/m, coupled / 3-D {r[True]:.3f}, "
            f"{seconds:.0f} s"
        )


if __name__ == "__main__":
    main()
