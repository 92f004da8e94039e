# Dam-break study (issue 5): the three wall treatments, free-surface outlines
# beside the VOF contour, trapped air, and the stability table. In-process
# runs at one resolution (config dam_break_study); the page
# report_dir/dam_break_study.html is part of `validate`.

rule dam_break_stability:
    output:
        json=f"{RESULTS}/dam_break_study/stability.json",
    log:
        f"{RESULTS}/logs/dam_break_study/stability.log",
    benchmark:
        f"{RESULTS}/benchmarks/dam_break_study/stability.tsv"
    input:
        code=["validation/benchmarks/dam_break_stability.py", "validation/benchmarks/dam_break_front.py"],
    params:
        spacing=DAM_BREAK_STUDY.get("stability_spacing", 0.0073),
        rows=DAM_BREAK_STUDY.get("stability_rows", "default"),
        max_wall=DAM_BREAK_STUDY.get("stability_max_wall", 240.0),
        t_end=DAM_BREAK_STUDY.get("t_end", 1.0),
    # the rows run on one Numba thread (validation.benchmarks.dam_break_stability.ROW_THREADS)
    threads: 1
    priority: stability_priority
    resources:
        mem_mb=study_mem_mb,
        runtime=stability_runtime,
    conda:
        "../envs/workbench.yaml"
    script:
        "../scripts/dam_break_study.py"


rule air_robustness:
    """Real air (1/1000): the obstacle case and the spillway at two resolutions and from two perturbed
    starts (validation/benchmarks/air_robustness.py, issue 9 item 6); only where dam_break_study.air_robustness
    is on (hours on one thread). Its rows keep their run folders: a rerun keeps the rows that ended
    and resumes an interrupted one."""
    output:
        json=f"{RESULTS}/dam_break_study/air_robustness.json",
    log:
        f"{RESULTS}/logs/dam_break_study/air_robustness.log",
    benchmark:
        f"{RESULTS}/benchmarks/dam_break_study/air_robustness.tsv"
    input:
        code=["validation/benchmarks/air_robustness.py"],
    params:
        # the rows' run folders beside the summary: results/<profile>/dam_break_study/air_robustness/
        runs=lambda w, output: str(Path(output.json).with_suffix("")),
        t_end=DAM_BREAK_STUDY.get("air_robustness_t_end", 1.0),
    threads: 1
    resources:
        mem_mb=air_robustness_mem_mb,
        runtime=air_robustness_runtime,
    conda:
        "../envs/workbench.yaml"
    script:
        "../scripts/dam_break_study.py"


rule dam_break_gate:
    """The release by a lifted gate against the instant release (validation/benchmarks/dam_break_gate.py)."""
    output:
        json=f"{RESULTS}/dam_break_study/gate.json",
    log:
        f"{RESULTS}/logs/dam_break_study/gate.log",
    benchmark:
        f"{RESULTS}/benchmarks/dam_break_study/gate.tsv"
    input:
        code=["validation/benchmarks/dam_break_gate.py", "validation/benchmarks/dam_break_front.py"],
    params:
        spacing=DAM_BREAK_STUDY.get("gate_spacing", 0.0073),
        speeds=DAM_BREAK_STUDY.get("gate_speeds", []),
        t_end=DAM_BREAK_STUDY.get("t_end", 1.0),
    threads: 1
    priority: gate_priority
    resources:
        mem_mb=gate_mem_mb,
        runtime=gate_runtime,
    conda:
        "../envs/workbench.yaml"
    script:
        "../scripts/dam_break_study.py"


rule dam_break_study:
    input:
        # real air's rows, where the profile runs them (config dam_break_study.air_robustness)
        unpack(air_robustness_input),
        foam_dam_break=_finest_foam_fields("dam_break"),
        foam_obstacle=_finest_foam_fields("dam_break_obstacle"),
        stability=rules.dam_break_stability.output.json,
        gate=rules.dam_break_gate.output.json,
        # the obstacle's jet from the benchmark's own runs (validation/benchmarks/dam_break_obstacle_jet.py)
        obstacle_sph_runs=solver_outputs("dam_break_obstacle", "sph", "run"),
        obstacle_sph_fields=solver_outputs("dam_break_obstacle", "sph", "fields.nc"),
        obstacle_foam_cases=solver_outputs("dam_break_obstacle", "foam", "case"),
        obstacle_foam_fields=solver_outputs("dam_break_obstacle", "foam", "fields.nc"),
        code=["validation/benchmarks/dam_break.py", "validation/benchmarks/dam_break_front.py",
              "validation/benchmarks/dam_break_obstacle_jet.py"],
    output:
        page=f"{REPORT}/dam_break_study.html",
        figures=directory(f"{REPORT}/dam_break_study_figures"),
        json=f"{RESULTS}/dam_break_study/study.json",
    log:
        f"{RESULTS}/logs/dam_break_study/study.log",
    benchmark:
        f"{RESULTS}/benchmarks/dam_break_study/study.tsv"
    params:
        spacing=DAM_BREAK_STUDY.get("spacing", 0.00365),
        obstacle_spacing=DAM_BREAK_STUDY.get("obstacle_spacing", DAM_BREAK_STUDY.get("spacing", 0.00365)),
        t_end=DAM_BREAK_STUDY.get("t_end", 1.0),
    threads: study_threads
    priority: study_priority
    resources:
        mem_mb=study_mem_mb,
        runtime=study_runtime,
    conda:
        "../envs/workbench.yaml"
    script:
        "../scripts/dam_break_study.py"
