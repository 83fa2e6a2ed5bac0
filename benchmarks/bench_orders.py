"""What the order content costs a sweep: the median time of one NLTV sweep of a default case
(the Tp~ = 0.2 mean-load case on the default grid and solver), beside the median time of the
reduction alone (:func:`gearpipe.orders.record_orders` of every swept record: folding, FFT,
mesh-force statistics). Prints both and their ratio.

Run: ``python benchmarks/bench_orders.py`` (the machines are shared: medians of repeats).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from timing import median_time  # noqa: E402

from gearpipe._kernels import sweep_kernel  # noqa: E402
from gearpipe.eom import GearPairParameters  # noqa: E402
from gearpipe.integrate import Discretisation, record_options, step_options, sweep_table  # noqa: E402
from gearpipe.mesh import HarmonicMeshModel  # noqa: E402
from gearpipe.options import FrequencyGrid, SolverOptions  # noqa: E402
from gearpipe.orders import node_stiffness, record_orders  # noqa: E402
from gearpipe.sweep import sweep  # noqa: E402

BASELINE = dict(
    Tp=0.2, xi=0.03, eta=0.75, ea_1=0.5, ka_1=0.05, lpa_1=0.01, lga_1=0.01, phik_1=-4 * np.pi / 5, phie_1=np.pi / 2
)


def main() -> None:
    mesh, pair = HarmonicMeshModel.from_parameters(BASELINE), GearPairParameters(0.2, 0.03, 0.75)
    options, omegas = SolverOptions(), FrequencyGrid().values()
    sweep(mesh, pair, omegas[:2], options)  # compile
    t_sweep = median_time(lambda: sweep(mesh, pair, omegas, options), repeat=3)
    # The records the sweep reduces: one kernel pass at the configured steps (the grid's
    # frequencies above the low-frequency step increase share one table).
    disc = Discretisation(mesh, pair, options.steps_per_period)
    n = options.steps_per_period
    sel = omegas[[disc.steps(w) == n for w in omegas]]
    record = np.empty((sel.size, 2, options.record_periods * n))
    sweep_kernel(
        sel,
        sweep_table(disc.table(n), sel),
        step_options(True, n, options),
        record_options(options),
        pair.static_equilibrium(),
        0.0,
        record,
    )
    k = node_stiffness(mesh, n)
    periods = [1] * sel.size  # a period-one state: fold over one period (the common case)

    def reduce_all():
        for j in range(sel.size):
            record_orders(record[j, 0], record[j, 1], n, periods[j], options.max_order, k, pair)

    t_reduce = median_time(reduce_all, repeat=5) * omegas.size / sel.size
    print(f"NLTV sweep of {omegas.size} frequencies (default solver, with stability): {t_sweep:.3f} s")
    print(
        f"order content of its {omegas.size} records: {t_reduce:.3f} s ({100 * t_reduce / t_sweep:.1f} % of the sweep)"
    )


if __name__ == "__main__":
    main()
