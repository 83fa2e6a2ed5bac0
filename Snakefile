# gearpipe workflow: frequency sweeps per case, study maps, steady-state details, figures.
# Rules only wire files to the gearpipe CLI; all logic is in the gearpipe package.
from snakemake.utils import min_version, validate

min_version("9.0")


configfile: "config/config.yaml"
report: "workflow/report/workflow.rst"


include: "workflow/rules/common.smk"
include: "workflow/rules/tca.smk"
include: "workflow/rules/sweeps.smk"
include: "workflow/rules/details.smk"
include: "workflow/rules/figures.smk"
include: "workflow/rules/stability.smk"


rule all:
    input:
        all_outputs(),
    default_target: True
