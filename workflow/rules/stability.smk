# The stability figures of a study's cases in one job (one start-up of matplotlib); one rule
# per study with continuation: true.
for _study in [s for s in WF.studies.values() if s.continuation]:

    rule:
        name:
            f"stability_figures_{_study.name}"
        input:
            sweeps=[f"{RESULTS}/{_study.name}/sweeps/{c.name}.parquet" for c in _study.cases],
            poincare=[f"{RESULTS}/{_study.name}/poincare/{c.name}.parquet" for c in _study.cases],
            branches=[f"{RESULTS}/{_study.name}/continuation/{c.name}.parquet" for c in _study.cases],
        output:
            [
                report(
                    stability_figure_path(_study.name, c.name),
                    caption="../report/stability.rst",
                    category="Stability",
                    subcategory=_study.name,
                    labels={"study": _study.name, "case": c.name},
                )
                for c in _study.cases
            ],
        params:
            study=_study.name,
            figures=stability_figure_commands(_study),
        log:
            f"{RESULTS}/logs/stability_figures/{_study.name}.log",
        shell:
            "python -m gearpipe figures {params.figures:q} 2> {log:q}"
