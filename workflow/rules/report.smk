# Stage 5: a page per benchmark with its figures, then the index (summary
# table) and the PDF with the same content.


rule report_page:
    input:
        unpack(compare_inputs),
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
    conda:
        "../envs/workbench.yaml"
    script:
        "../scripts/report_page.py"


rule report_index:
    input:
        unpack(dam_break_study_report_inputs),
        metrics=expand(f"{RESULTS}/{{benchmark}}/metrics.json", benchmark=RUNNABLE),
        pages=expand(f"{REPORT}/{{benchmark}}.html", benchmark=RUNNABLE),
        figures=expand(f"{REPORT}/{{benchmark}}_figures", benchmark=RUNNABLE),
        code=REPORT_CODE,
    output:
        index=report(f"{REPORT}/index.html", category="index", caption="../report/index.rst"),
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
    conda:
        "../envs/workbench.yaml"
    script:
        "../scripts/report_index.py"
