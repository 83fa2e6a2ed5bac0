rule study_figures:
    """All cases of a study in one map table, with the steady-state class; and, in the same job
    (one start-up for all), the frequency response, steady-state map and impact map drawn from
    it and the NVH figures (order tracking, order colour map, dynamic factor; docs/nvh.md), also
    from the order tables of its cases."""
    input:
        sweeps=study_sweeps,
        orders=study_orders,
    output:
        map=f"{RESULTS}/{{study}}/map.parquet",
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
        commands=study_figure_commands,
    log:
        f"{RESULTS}/logs/study_figures/{{study}}.log",
    shell:
        "python -m gearpipe batch {params.commands:q} 2> {log:q}"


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
