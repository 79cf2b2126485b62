"""The reproduction report: thesis values (config/thesis_values.yaml) next to results/summary.json, and the figure list."""
from lmicontrol.files import read_json, read_yaml, write_text
from lmicontrol.pipeline import load_figure_registry, setup_script
from lmicontrol.report import reproduction_report, reproduction_table_html

setup_script(snakemake)
summary = read_json(snakemake.input.summary)
thesis_values = read_yaml(snakemake.input.thesis_values)
figures = load_figure_registry(snakemake.input.figures)
write_text(snakemake.output.report, reproduction_report(summary, thesis_values, figures))
write_text(snakemake.output.html, reproduction_table_html(summary, thesis_values, figures))
