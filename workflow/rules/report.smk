# Stage 5: a page per benchmark with its figures, the run's summary.json
# (every metric, threshold, pass, cost, commit, versions: validation/scoring/baseline.py),
# then the index (summary table, change against validation/baselines/<profile>.json)
# and the PDF with the same content.

BASELINE = f"validation/baselines/{config['profile']}.json"


rule report_page:
    input:
        unpack(compare_inputs),
        # the profile's stored baseline, when there is one: the lead box names a regression
        unpack(lambda w: {"baseline": BASELINE} if Path(BASELINE).exists() else {}),
        metrics=rules.compare.output.metrics,
        code=REPORT_CODE,
    output:
        page=f"{REPORT}/{{benchmark}}.html",
        figures=report(
            directory(f"{REPORT}/{{benchmark}}_figures"),
            patterns=["{name}.png"],
            category="{benchmark}",
            caption="../report/figure.rst",
        ),
    log:
        f"{RESULTS}/logs/{{benchmark}}/report_page.log",
    benchmark:
        f"{RESULTS}/benchmarks/{{benchmark}}/report_page.tsv"
    params:
        benchmark=lambda w: BENCHMARKS[w.benchmark],
        available=lambda w: AVAILABLE[w.benchmark],
        reference_data="validation/reference_data",
    threads: 1
    resources: **LIGHT  # workflow/rules/resources.smk
    conda:
        "../envs/workbench.yaml"
    script:
        "../scripts/report_page.py"


rule summary:
    input:
        metrics=expand(f"{RESULTS}/{{benchmark}}/metrics.json", benchmark=RUNNABLE),
        code=["validation/scoring/baseline.py"],
    output:
        summary=f"{RESULTS}/summary.json",
    log:
        f"{RESULTS}/logs/summary.log",
    params:
        profile=config["profile"],
        benchmarks=BENCHMARKS,
        available=AVAILABLE,
        runnable=RUNNABLE,
    threads: 1
    resources: **LIGHT  # workflow/rules/resources.smk
    conda:
        "../envs/workbench.yaml"
    script:
        "../scripts/report_summary.py"


rule report_index:
    input:
        unpack(dam_break_study_report_inputs),
        # the profile's stored baseline, when there is one
        unpack(lambda w: {"baseline": BASELINE} if Path(BASELINE).exists() else {}),
        summary=rules.summary.output.summary,
        metrics=expand(f"{RESULTS}/{{benchmark}}/metrics.json", benchmark=RUNNABLE),
        pages=expand(f"{REPORT}/{{benchmark}}.html", benchmark=RUNNABLE),
        figures=expand(f"{REPORT}/{{benchmark}}_figures", benchmark=RUNNABLE),
        code=REPORT_CODE + ["validation/scoring/baseline.py"],
    output:
        index=report(f"{REPORT}/index.html", category="index", caption="../report/index.rst"),
        figures=directory(f"{REPORT}/index_figures"),
        pdf=config["pdf"],
    log:
        f"{RESULTS}/logs/report_index.log",
    benchmark:
        f"{RESULTS}/benchmarks/report_index.tsv"
    params:
        profile=config["profile"],
        benchmarks=BENCHMARKS,
        available=AVAILABLE,
        runnable=RUNNABLE,
    threads: 1
    resources: **LIGHT  # workflow/rules/resources.smk
    conda:
        "../envs/workbench.yaml"
    script:
        "../scripts/report_index.py"
