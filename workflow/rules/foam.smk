# Stage 2: run the OpenFOAM twin case of a benchmark at one resolution, and
# sample it on the shared grid (validation/foam/ does both).


rule foam_run:
    input:
        case_files=foam_case_files,
    output:
        case=directory(f"{RESULTS}/{{benchmark}}/foam/{{res}}/case"),
    log:
        f"{RESULTS}/logs/{{benchmark}}/foam_run_{{res}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/{{benchmark}}/foam_run_{{res}}.tsv"
    params:
        case=lambda w: BENCHMARKS[w.benchmark]["foam"]["case"],
        settings=foam_settings,
        fail_on_error=config.get("fail_on_solver_error", False),
    # MPI ranks: one per 40,000 cells; one rank below (workflow/rules/resources.smk)
    threads: foam_threads
    priority: foam_run_priority
    resources:
        mem_mb=foam_mem_mb,
        runtime=foam_runtime,
    conda:
        "../envs/workbench.yaml"
    script:
        "../scripts/foam_run.py"


rule foam_sample:
    input:
        case=rules.foam_run.output.case,
        code=FOAM_SAMPLE_CODE,
    output:
        fields=f"{RESULTS}/{{benchmark}}/foam/{{res}}/fields.nc",
    log:
        f"{RESULTS}/logs/{{benchmark}}/foam_sample_{{res}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/{{benchmark}}/foam_sample_{{res}}.tsv"
    params:
        grid=lambda w: BENCHMARKS[w.benchmark]["grid"],
    threads: 1
    resources:
        mem_mb=foam_sample_mem_mb,
        runtime=light_runtime,
    conda:
        "../envs/workbench.yaml"
    script:
        "../scripts/foam_sample.py"
