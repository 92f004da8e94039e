# Stage 1: run the SPH scene of a benchmark at one resolution. The solver writes
# into run.partial/ beside the output and it becomes run/ when it ends; a run
# stopped by SIGTERM or Ctrl-C (a cluster's time limit) fails the job and the
# next attempt resumes it from its last snapshot (workflow/scripts/sph_run.py).


# Stage 0: compile each distinct kernel set of a benchmark's SPH runs once, before they fan out
# (`Simulation.compile_kernels`: the Numba types of every run, one compile per distinct set, and
# the interpolation kernel of sph_grid). The runs then load the kernels from Numba's cache instead of
# each compiling its own copy at the same time, and their timed loops hold no compile. Its record:
# the log (seconds per kernel set, compiled or found in the cache) and benchmarks/<b>/sph_kernels.tsv.
rule sph_kernels:
    input:
        scene_file=sph_scene_file,
    output:
        # temporary: made again (a quick load from the cache when nothing changed) whenever runs are to be made
        kernels=temp(f"{RESULTS}/{{benchmark}}/sph/kernels.json"),
    log:
        f"{RESULTS}/logs/{{benchmark}}/sph_kernels.log",
    benchmark:
        f"{RESULTS}/benchmarks/{{benchmark}}/sph_kernels.tsv"
    params:
        scene=lambda w: BENCHMARKS[w.benchmark]["sph"]["scene"],
        runs=sph_runs_settings,
        scenes=sph_runs_scenes,
    # Numba compiles on one thread
    threads: 1
    # before its benchmark's runs, the longest first (workflow/rules/resources.smk)
    priority: sph_kernels_priority
    resources:
        mem_mb=sph_kernels_mem_mb,
        runtime=sph_kernels_runtime,
    conda:
        "../envs/workbench.yaml"
    script:
        "../scripts/sph_kernels.py"


rule sph_run:
    input:
        scene_file=sph_scene_file,
        kernels=sph_kernels_input,
    output:
        run=directory(f"{RESULTS}/{{benchmark}}/sph/{{res}}/run"),
    log:
        f"{RESULTS}/logs/{{benchmark}}/sph_run_{{res}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/{{benchmark}}/sph_run_{{res}}.tsv"
    params:
        command=sph_command(),
        scene=sph_scene,
        settings=sph_settings,
        fail_on_error=config.get("fail_on_solver_error", False),
    # Numba threads: one per 20,000 particles (workflow/rules/resources.smk)
    threads: sph_threads
    priority: sph_run_priority
    resources:
        mem_mb=sph_mem_mb,
        runtime=sph_runtime,
    conda:
        "../envs/workbench.yaml"
    script:
        "../scripts/sph_run.py"
