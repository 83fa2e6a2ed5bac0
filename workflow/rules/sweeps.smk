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
        coast=coast_param,
    log:
        f"{RESULTS}/logs/condense/{{load_case}}.log",
    priority: 3
    resources:
        mem_mb=500,
        runtime=5,
    shell:
        "python -m gearpipe condense {input.table:q} {params.coast:q} --pair {params.pair:q} --name {wildcards.load_case:q}"
        " --out {output.condensed:q} --groups {output.groups:q} 2> {log:q}"


rule compile_kernels:
    """Compile the numba kernels once into their on-disk cache, so that the first parallel sweeps
    load them instead of each compiling them (``ancient``: the marker never reruns a job)."""
    output:
        COMPILED_KERNELS,
    log:
        f"{RESULTS}/logs/compile_kernels/compile_kernels.log",
    priority: 4
    resources:
        mem_mb=500,
        runtime=5,
    shell:
        "python -m gearpipe compile --out {output:q} 2> {log:q}"


rule sweep:
    """Increasing, decreasing and LTV sweeps of one case: its sweep, Poincaré and order tables
    (the cases of the studies without continuation; see sweep_and_continuation). A case the
    same as one of another study (the baseline that several studies vary about) takes that
    case's tables instead, relabelled (``gearpipe copy-sweep``; docs/workflow.md)."""
    wildcard_constraints:
        study=studies_regex(continuation=False),
    input:
        unpack(sweep_inputs),
    output:
        **sweep_tables("{study}", "{case}"),
    params:
        args=sweep_args,
    log:
        f"{RESULTS}/logs/sweep/{{study}}/{{case}}.log",
    priority: 2
    resources:
        mem_mb=500,
        runtime=20,
    shell:
        "python -m gearpipe {params.args:q} 2> {log:q}"


use rule sweep as sweep_and_continuation with:
    """The sweeps of a case of a study with ``continuation: true`` and, in the same job (one
    start-up of the compiled kernels for both), the periodic branches continued from them."""
    wildcard_constraints:
        study=studies_regex(continuation=True),
    output:
        **sweep_tables("{study}", "{case}"),
        continuation=f"{RESULTS}/{{study}}/continuation/{{case}}.parquet",
    log:
        f"{RESULTS}/logs/sweep_and_continuation/{{study}}/{{case}}.log",
