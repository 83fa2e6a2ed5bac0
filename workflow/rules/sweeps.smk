rule sweep:
    """Increasing, decreasing and LTV sweeps of one case: its sweep and Poincaré tables."""
    output:
        sweep=f"{RESULTS}/{{study}}/sweeps/{{case}}.parquet",
        poincare=f"{RESULTS}/{{study}}/poincare/{{case}}.parquet",
    params:
        spec=case_spec,
    log:
        f"{RESULTS}/logs/sweep/{{study}}/{{case}}.log",
    resources:
        mem_mb=500,
        runtime=20,
    shell:
        "{GEARPIPE} sweep --spec {params.spec:q} --out {output.sweep} --poincare {output.poincare} 2> {log}"


rule study_map:
    """All cases of a study in one map table, with the steady-state class."""
    input:
        study_sweeps,
    output:
        f"{RESULTS}/{{study}}/map.parquet",
    params:
        title=lambda w: WF.studies[w.study].title,
    log:
        f"{RESULTS}/logs/map/{{study}}.log",
    resources:
        mem_mb=500,
        runtime=5,
    shell:
        "{GEARPIPE} map {input} --title {params.title:q} --out {output} 2> {log}"
