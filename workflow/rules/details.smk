rule detail:
    """Time history and spectrum of one case at the detail frequencies, from its Poincaré table."""
    input:
        poincare=lambda w: f"{RESULTS}/{detail_case(w).study}/poincare/{detail_case(w).name}.parquet",
        condensed=lambda w: condensed_table(detail_case(w)),
    output:
        time=f"{RESULTS}/details/{{detail}}/time.parquet",
        spectrum=f"{RESULTS}/details/{{detail}}/spectrum.parquet",
    params:
        spec=lambda w: detail_case(w).to_json(),
        direction=lambda w: WF.details[w.detail].direction,
        omega=lambda w: [gearpipe.config.omega_text(x) for x in WF.details[w.detail].omegas],
        condensed=lambda w, input: condensed_arg(input.condensed),
    log:
        f"{RESULTS}/logs/detail/{{detail}}.log",
    resources:
        mem_mb=500,
        runtime=5,
    shell:
        "python -m gearpipe detail --spec {params.spec:q} {params.condensed:q} --poincare {input.poincare:q} --direction {params.direction:q}"
        " --omega {params.omega:q} --out-time {output.time:q} --out-spectrum {output.spectrum:q} 2> {log:q}"
