"""The slice model of the flank contact analysis against a 3-D finite-element tooth between the
real flanks of a face-milled pair (docs/tca.md §2).

ISO 23509 Annex F sample 1 (spiral bevel 14/39) and sample 2 (hypoid 13/42), each member's tooth
loaded on its drive and on its coast flank: the contact line of the unloaded contact analysis
(21 face slices, 16 roll angles; the tooth pair and roll angle with the most cells), one patch
per cell, each loaded in turn by a Hertzian pressure of half-width 0.5 m_mn.
`fe_flank.fe_flank_influence` gives their work-conjugate influence matrix F by quadratic
tetrahedra (the tooth built in at its root cone); `fe_flank.flank_slice_influence` gives the
slice model's for the same patches, as the loaded contact analysis builds it (the side's virtual
cylindrical gear in its normal section at each cell's taper-scaled height, plane-strain FE on
the same rigid base; slices independent or coupled). Printed: the stiffness 1ᵀF⁻¹1 of a uniform
approach of the loaded patches, slice model over 3-D; the ratio of the diagonal entries; the
virtual tooth's normal thickness at its reference circle beside the blank's mean normal
thickness; then one case on three meshes (the 3-D reference's convergence) and the wall time of
each solve.

With ``--figure`` also the forces each patch takes for a uniform approach on the drive side, 3-D
against the slice model, into docs/figures/flank_tooth_against_fe.png.

Run:  python benchmarks/bench_fe_flank.py [--figure]       (about 10 minutes, 1.5 GB)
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
#: The docs' figure (``--figure``): the forces of a uniform approach along each contact line.
FIGURE = "docs/figures/flank_tooth_against_fe.png"
MEMBERS = ("pinion", "gear")


def design(sample):
    return FaceMilledDesign(BlankDesign.from_depth_factors(**sample["design"]), face_cells=21, profile_points=9)


def compare(d, member, cells=CELLS, side="drive"):
    start = time.perf_counter()
    result = fe_flank.flank_comparison(d, side, member, cells)
    seconds = time.perf_counter() - start
    k3 = np.linalg.inv(result.face.influence).sum()
    ratios = {c: result.stiffness_ratio(c) for c in (False, True)}
    diagonal = np.diag(result.coupled) / np.diag(result.face.influence)
    return result, k3, ratios, diagonal, seconds


def thicknesses(d, member, side="drive"):
    section = virtual_pair(d.frame, side).normal_section()
    r = section.reference_radii[member]
    virtual = 2 * r * float(section.half_thickness_angle(r, member))
    return virtual, d.frame.v(f"smn{member + 1}")


def main(figure=False):
    print(
        "| pair | side | member | patches | independent / 3-D | coupled / 3-D | diagonal, coupled / 3-D | "
        "virtual / blank normal thickness | 3-D solve [s] |"
    )
    print("|---|---|---|---|---|---|---|---|---|")
    tables = {}
    for side in ("drive", "coast"):
        for label, sample in (("spiral bevel 14/39", SAMPLE_1), ("hypoid 13/42", SAMPLE_2)):
            d = design(sample)
            for member in (0, 1):
                result, _, r, diagonal, seconds = compare(d, member, side=side)
                if side == "drive":
                    tables[f"{label}, {MEMBERS[member]}"] = result.to_pandas()
                virtual, blank = thicknesses(d, member, side)
                print(
                    f"| {label} | {side} | {MEMBERS[member]} | {len(result.face.slices)} | {r[False]:.3f} | "
                    f"{r[True]:.3f} | "
                    f"{diagonal.min():.2f}–{diagonal.max():.2f} | {virtual * 1e3:.2f} / {blank * 1e3:.2f} mm | "
                    f"{seconds:.0f} |"
                )
    if figure:
        from gearpipe.tca.figures import flank_comparison_figure, save_figure

        save_figure(flank_comparison_figure(tables), FIGURE)
        print(f"wrote {FIGURE}")
    print("\nconvergence, hypoid 13/42 pinion:")
    d = design(SAMPLE_2)
    for cells in ((16, 8, 4), (24, 12, 6), (32, 16, 6)):
        result, k3, r, _, seconds = compare(d, 0, cells)
        print(
            f"  cells {cells}: {result.face.nodes} vertices, 3-D stiffness {k3:.4e} N/m, coupled / 3-D {r[True]:.3f}, "
            f"{seconds:.0f} s"
        )


if __name__ == "__main__":
    main(figure="--figure" in sys.argv)
