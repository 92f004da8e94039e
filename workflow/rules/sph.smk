# Stage 1: run the SPH scene of a benchmark at one resolution.


rule sph_run:
    output:
        run=directory(f"{RESULTS}/{{benchmark}}/sph/{{res}}/run"),
    log:
        f"{RESULTS}/logs/{{benchmark}}/sph_run_{{res}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/{{benchmark}}/sph_run_{{res}}.tsv"
    params:
        command=sph_command(),
        scene=lambda w: BENCHMARKS[w.benchmark]["sph"]["scene"],
        settings=sph_settings,
        fail_on_error=config.get("fail_on_solver_error", False),
    threads: 2
    conda:
        "../envs/workbench.yaml"
    script:
        "../scripts/sph_run.py"
