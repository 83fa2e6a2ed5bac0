# NVH figures of each study (docs/nvh.md): order tracking, order colour map, dynamic factor.
# One job per study draws all three from its map table and the order tables the sweeps wrote.


rule nvh_figures:
    """Order tracking, order colour map and dynamic factor of one study, in one job."""
    input:
        map=f"{RESULTS}/{{study}}/map.parquet",
        orders=study_orders,
    output:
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
    log:
        f"{RESULTS}/logs/nvh_figures/{{study}}.log",
    shell:
        "python -m gearpipe figure nvh {input.map:q} {input.orders:q} --out-order-tracking {output.order_tracking:q}"
        " --out-order-map {output.order_map:q} --out-dynamic-factor {output.dynamic_factor:q} 2> {log:q}"
