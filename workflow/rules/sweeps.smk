rule condense:
    """Contact cells of one load case to mesh parameters per roll angle and its Eq. (6) groups."""
    input:
        table=contact_table,
        coast=coast_table,
    output:
        condensed=f"{RESULTS}/exact/condensed/{{load_case}}.parquet",
        groups=f"{RESULTS}/exact/condensed/{{load_case}}_groups.parquet",
    params:
        pair=gear_pair_json,
        coast=lambda w, input: ["--coast", input.coast[0]] if input.coast else [],
    log:
        f"{RESULTS}/logs/condense/{{load_case}}.log",
    resources:
        mem_mb=500,
        runtime=5,
    shell:
        "python -m gearpipe condense {input.table:q} {params.coast:q} --pair {params.pair:q} --name {wildcards.load_case:q}"
        " --out {output.condensed:q} --groups {output.groups:q} 2> {log:q}"


rule sweep:
    """Increasing, decreasing and LTV sweeps of one case: its sweep, Poincaré and order tables."""
    input:
        condensed=lambda w: condensed_table(WF.case(w.study, w.case)),
    output:
        sweep=f"{RESULTS}/{{study}}/sweeps/{{case}}.parquet",
        poincare=f"{RESULTS}/{{study}}/poincare/{{case}}.parquet",
        orders=f"{RESULTS}/{{study}}/orders/{{case}}.parquet",
    params:
        spec=case_spec,
        condensed=lambda w, input: condensed_arg(input.condensed),
    log:
        f"{RESULTS}/logs/sweep/{{study}}/{{case}}.log",
    resources:
        mem_mb=500,
        runtime=20,
    shell:
        "python -m gearpipe sweep --spec {params.spec:q} {params.condensed:q} --out {output.sweep:q} --poincare {output.poincare:q}"
        " --orders {output.orders:q} 2> {log:q}"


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
        "python -m gearpipe map {input:q} --title {params.title:q} --out {output:q} 2> {log:q}"
