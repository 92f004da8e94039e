# SPH-LES validation workbench: `snakemake validate` runs every enabled
# benchmark with SPH and OpenFOAM at three or more resolutions, grids both on
# the same points, compares them with theory / experiment, and writes the
# HTML report (config report_dir) and the PDF (config pdf).
#   snakemake validate --cores 2                                  # default profile
#   snakemake validate --cores 2 --configfile config/smoke.yaml   # CI smoke profile
from snakemake.utils import min_version, validate

min_version("8.0")


configfile: "config/config.yaml"


validate(config, "workflow/schemas/config.schema.yaml")


include: "workflow/rules/common.smk"
include: "workflow/rules/sph.smk"
include: "workflow/rules/foam.smk"
include: "workflow/rules/grid.smk"
include: "workflow/rules/compare.smk"
include: "workflow/rules/report.smk"
include: "workflow/rules/dam_break.smk"


rule validate:
    default_target: True
    input:
        index=f"{REPORT}/index.html",
        pdf=config["pdf"],
        dam_break_study=dam_break_study_targets(),
