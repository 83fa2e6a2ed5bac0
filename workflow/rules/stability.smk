rule continuation:
    """Periodic branches of one case continued in ω~, with Floquet multipliers and bifurcations."""
    input:
        sweep=f"{RESULTS}/{{study}}/sweeps/{{case}}.parquet",
        poincare=f"{RESULTS}/{{study}}/poincare/{{case}}.parquet",
        condensed=case_condensed,
    output:
        f"{RESULTS}/{{study}}/continuation/{{case}}.parquet",
    params:
        spec=case_spec,
        condensed=condensed_param,
    log:
        f"{RESULTS}/logs/continuation/{{study}}/{{case}}.log",
    resources:
        mem_mb=500,
        runtime=10,
    shell:
        "python -m gearpipe continuation --spec {params.spec:q} {params.condensed:q} --sweep {input.sweep:q}"
        " --poincare {input.poincare:q} --out {output:q} 2> {log:q}"


rule stability_figure:
    input:
        sweep=f"{RESULTS}/{{study}}/sweeps/{{case}}.parquet",
        poincare=f"{RESULTS}/{{study}}/poincare/{{case}}.parquet",
        branches=f"{RESULTS}/{{study}}/continuation/{{case}}.parquet",
    output:
        report(
            f"{RESULTS}/{{study}}/stability/{{case}}.png",
            caption="../report/stability.rst",
            category="Stability",
            subcategory="{study}",
            labels={"study": "{study}", "case": "{case}"},
        ),
    log:
        f"{RESULTS}/logs/stability_figure/{{study}}/{{case}}.log",
    shell:
        "python -m gearpipe figure stability {input.sweep:q} {input.poincare:q} {input.branches:q} --out {output:q} 2> {log:q}"
