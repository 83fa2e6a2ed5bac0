rule detail:
    """Time history and spectrum of one case at the detail frequencies, from its Poincaré table."""
    input:
        poincare=detail_table("poincare"),
        condensed=detail_condensed,
    output:
        time=f"{RESULTS}/details/{{detail}}/time.parquet",
        spectrum=f"{RESULTS}/details/{{detail}}/spectrum.parquet",
    params:
        spec=lambda w: detail_case(w).to_json(),
        direction=lambda w: WF.details[w.detail].direction,
        omega=lambda w: [gearpipe.config.omega_text(x) for x in WF.details[w.detail].omegas],
        condensed=condensed_param,
    log:
        f"{RESULTS}/logs/detail/{{detail}}.log",
    priority: 1
    resources:
        mem_mb=500,
        runtime=5,
    shell:
        "python -m gearpipe detail --spec {params.spec:q} {params.condensed:q} --poincare {input.poincare:q} --direction {params.direction:q}"
        " --omega {params.omega:q} --out-time {output.time:q} --out-spectrum {output.spectrum:q} 2> {log:q}"
