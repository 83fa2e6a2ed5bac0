rule study_figures:
    """Frequency response, steady-state map and impact map of a study, from its map table, and
    its NVH figures (order tracking, order colour map, dynamic factor; docs/nvh.md), also from the
    order tables of its cases, in one job (one start-up of matplotlib for the six)."""
    input:
        map=f"{RESULTS}/{{study}}/map.parquet",
        orders=study_orders,
    output:
        frequency_response=report(
            f"{RESULTS}/{{study}}/frequency_response.png",
            caption="../report/frequency_response.rst",
            category="Frequency response",
            labels={"study": "{study}"},
        ),
        steady_state_map=report(
            f"{RESULTS}/{{study}}/steady_state_map.png",
            caption="../report/steady_state_map.rst",
            category="Steady-state maps",
            labels={"study": "{study}"},
        ),
        impact_map=report(
            f"{RESULTS}/{{study}}/impact_map.png",
            caption="../report/impact_map.rst",
            category="Impact maps",
            labels={"study": "{study}"},
        ),
        order_tracking=report(
            f"{RESULTS}/{{study}}/order_tracking.png",
            caption="../report/order_tracking.rst",
            category="NVH",
            labels={"study": "{study}", "figure": "order tracking"},
        ),
        order_map=report(
            f"{RESULTS}/{{study}}/order_map.png",
            caption="../report/order_map.rst",
            category="NVH",
            labels={"study": "{study}", "figure": "order map"},
        ),
        dynamic_factor=report(
            f"{RESULTS}/{{study}}/dynamic_factor.png",
            caption="../report/dynamic_factor.rst",
            category="NVH",
            labels={"study": "{study}", "figure": "dynamic factor"},
        ),
    params:
        figures=study_figure_commands,
    log:
        f"{RESULTS}/logs/study_figures/{{study}}.log",
    shell:
        "python -m gearpipe figures {params.figures:q} 2> {log:q}"


rule mesh_parameters_figure:
    input:
        condensed_tables_of_load_cases,
    output:
        report(
            f"{RESULTS}/exact/mesh_parameters.png",
            caption="../report/mesh_parameters.rst",
            category="Model",
            labels={"figure": "mesh parameters"},
        ),
    log:
        f"{RESULTS}/logs/mesh_parameters_figure/mesh_parameters.log",
    shell:
        "python -m gearpipe figure mesh-parameters {input:q} --out {output:q} 2> {log:q}"


# The figures of one detail, its steady state at each of its frequencies and its time
# histories, in one job: they share its tables, and one start-up of matplotlib draws them all.
# One rule per detail (a detail has as many frequencies, so figures, as its config entry gives).
for _name, _detail in WF.details.items():

    rule:
        name:
            f"detail_figures_{_name}"
        input:
            sweep=detail_table_of(_detail, "sweeps"),
            time=f"{RESULTS}/details/{_name}/time.parquet",
            spectrum=f"{RESULTS}/details/{_name}/spectrum.parquet",
        output:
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
            figures=detail_figure_commands(_name),
        log:
            f"{RESULTS}/logs/detail_figures/{_name}.log",
        shell:
            "python -m gearpipe figures {params.figures:q} 2> {log:q}"


rule dead_zone_figure:
    output:
        report(
            f"{RESULTS}/figures/dead_zone.png",
            caption="../report/dead_zone.rst",
            category="Model",
            labels={"figure": "dead zone"},
        ),
    log:
        f"{RESULTS}/logs/dead_zone_figure/dead_zone.log",
    shell:
        "python -m gearpipe figure dead-zone --out {output:q} 2> {log:q}"
