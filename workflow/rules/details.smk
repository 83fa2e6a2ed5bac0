# One job per detail: its time histories and spectra at its frequencies, from its case's
# Poincaré table, and, in the same process (one start-up of the kernels and of matplotlib), its
# figures: the steady state at each frequency and the time histories beside the frequency
# response. One rule per detail, as a detail has as many frequencies (so figures) as its config
# entry gives, and a rule with a wildcard has a fixed set of outputs.
for _name, _detail in WF.details.items():

    rule:
        name:
            f"detail_{_name}"
        input:
            poincare=detail_table_of(_detail, "poincare"),
            sweep=detail_table_of(_detail, "sweeps"),
            condensed=condensed_table(_detail.case),
        output:
            time=f"{RESULTS}/details/{_name}/time.parquet",
            spectrum=f"{RESULTS}/details/{_name}/spectrum.parquet",
            time_histories=report(
                f"{RESULTS}/details/{_name}/time_histories.png",
                caption="../report/time_histories.rst",
                category="Steady-state details",
                labels={"detail": _name, "omega": "all"},
            ),
            steady_states=[
                report(
                    path,
                    caption="../report/steady_state_detail.rst",
                    category="Steady-state details",
                    labels={"detail": _name, "omega": omega},
                )
                for omega, path in detail_figure_paths(_name).items()
            ],
        params:
            detail=_name,
            spec=_detail.case.to_json(),
            direction=_detail.direction,
            omega=[gearpipe.config.omega_text(x) for x in _detail.omegas],
            condensed=condensed_param,
            figures=detail_figure_commands(_name),
        log:
            f"{RESULTS}/logs/detail/{_name}.log",
        priority: 1
        resources:
            mem_mb=500,
            runtime=5,
        shell:
            "python -m gearpipe detail --spec {params.spec:q} {params.condensed:q} --poincare {input.poincare:q}"
            " --direction {params.direction:q} --omega {params.omega:q} --out-time {output.time:q}"
            " --out-spectrum {output.spectrum:q} --figures {params.figures:q} 2> {log:q}"
