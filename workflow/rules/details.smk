# One job per entry of the config's details (an entry without a case has a detail per case of
# its study): the time histories and spectra of each detail at its frequencies, from its case's
# Poincaré table, and, in the same process (one start-up of the kernels and of matplotlib),
# their figures: the steady state at each frequency and the time histories beside the frequency
# response. One rule per entry, as an entry has as many details and frequencies (so tables and
# figures) as the config gives, and a rule with a wildcard has a fixed set of outputs.
for _entry, _names in detail_entries().items():

    rule:
        name:
            f"details_{_entry}"
        input:
            poincare=[detail_table_of(WF.details[n], "poincare") for n in _names],
            sweeps=[detail_table_of(WF.details[n], "sweeps") for n in _names],
            condensed=[t for n in _names for t in condensed_table(WF.details[n].case)],
        output:
            tables=[f"{RESULTS}/details/{n}/{t}.parquet" for n in _names for t in ("time", "spectrum")],
            time_histories=[
                report(
                    f"{RESULTS}/details/{n}/time_histories.png",
                    caption="../report/time_histories.rst",
                    category="Steady-state details",
                    labels={"detail": n, "omega": "all"},
                )
                for n in _names
            ],
            steady_states=[
                report(
                    path,
                    caption="../report/steady_state_detail.rst",
                    category="Steady-state details",
                    labels={"detail": n, "omega": omega},
                )
                for n in _names
                for omega, path in detail_figure_paths(n).items()
            ],
        params:
            entry=_entry,
            commands=[line for n in _names for line in detail_commands(n)],
        log:
            f"{RESULTS}/logs/details/{_entry}.log",
        priority: 1
        resources:
            mem_mb=500,
            runtime=5,
        shell:
            "python -m gearpipe batch {params.commands:q} 2> {log:q}"
