rule frequency_response_figure:
    input:
        f"{RESULTS}/{{study}}/map.parquet",
    output:
        report(
            f"{RESULTS}/{{study}}/frequency_response.png",
            caption="../report/frequency_response.rst",
            category="Frequency response",
            labels={"study": "{study}"},
        ),
    log:
        f"{RESULTS}/logs/figure/{{study}}_frequency_response.log",
    shell:
        "python -m gearpipe figure frequency-response {input:q} --out {output:q} 2> {log:q}"


rule steady_state_map_figure:
    input:
        f"{RESULTS}/{{study}}/map.parquet",
    output:
        report(
            f"{RESULTS}/{{study}}/steady_state_map.png",
            caption="../report/steady_state_map.rst",
            category="Steady-state maps",
            labels={"study": "{study}"},
        ),
    log:
        f"{RESULTS}/logs/figure/{{study}}_steady_state_map.log",
    shell:
        "python -m gearpipe figure steady-state-map {input:q} --out {output:q} 2> {log:q}"


rule impact_map_figure:
    input:
        f"{RESULTS}/{{study}}/map.parquet",
    output:
        report(
            f"{RESULTS}/{{study}}/impact_map.png",
            caption="../report/impact_map.rst",
            category="Impact maps",
            labels={"study": "{study}"},
        ),
    log:
        f"{RESULTS}/logs/figure/{{study}}_impact_map.log",
    shell:
        "python -m gearpipe figure impact-map {input:q} --out {output:q} 2> {log:q}"


rule mesh_parameters_figure:
    input:
        lambda w: [f"{RESULTS}/exact/condensed/{name}.parquet" for name in WF.load_cases],
    output:
        report(
            f"{RESULTS}/exact/mesh_parameters.png",
            caption="../report/mesh_parameters.rst",
            category="Model",
            labels={"figure": "mesh parameters"},
        ),
    log:
        f"{RESULTS}/logs/figure/mesh_parameters.log",
    shell:
        "python -m gearpipe figure mesh-parameters {input:q} --out {output:q} 2> {log:q}"


rule detail_figure:
    input:
        time=f"{RESULTS}/details/{{detail}}/time.parquet",
        spectrum=f"{RESULTS}/details/{{detail}}/spectrum.parquet",
    output:
        report(
            f"{RESULTS}/details/{{detail}}/steady_state_omega-{{omega}}.png",
            caption="../report/steady_state_detail.rst",
            category="Steady-state details",
            labels={"detail": "{detail}", "omega": "{omega}"},
        ),
    log:
        f"{RESULTS}/logs/figure/{{detail}}_omega-{{omega}}.log",
    shell:
        "python -m gearpipe figure detail {input.time:q} {input.spectrum:q} --omega {wildcards.omega:q} --out {output:q} 2> {log:q}"


rule time_histories_figure:
    input:
        sweep=lambda w: f"{RESULTS}/{detail_case(w).study}/sweeps/{detail_case(w).name}.parquet",
        time=f"{RESULTS}/details/{{detail}}/time.parquet",
    output:
        report(
            f"{RESULTS}/details/{{detail}}/time_histories.png",
            caption="../report/time_histories.rst",
            category="Steady-state details",
            labels={"detail": "{detail}", "omega": "all"},
        ),
    log:
        f"{RESULTS}/logs/figure/{{detail}}_time_histories.log",
    shell:
        "python -m gearpipe figure time-histories {input.sweep:q} {input.time:q} --out {output:q} 2> {log:q}"


rule dead_zone_figure:
    output:
        report(
            f"{RESULTS}/figures/dead_zone.png",
            caption="../report/dead_zone.rst",
            category="Model",
            labels={"figure": "dead zone"},
        ),
    log:
        f"{RESULTS}/logs/figure/dead_zone.log",
    shell:
        "python -m gearpipe figure dead-zone --out {output:q} 2> {log:q}"
