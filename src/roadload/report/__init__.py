"""The self-contained HTML report of a results folder (interactive plotly.js charts, inline).

``write_report(folder)`` builds ``folder/report.html`` from the folder's files alone
(summary.json and the Parquet results), so ``roadload run`` and ``roadload report`` give the
same page. The section renderers take plain data and can be used on their own.
"""

from roadload.report._build import build_report, read_results, write_report
from roadload.report._evaluation import comfort_section, kc_section, rainflow_section
from roadload.report._fe_map import damage_map_page, write_damage_map_report
from roadload.report._html import Grid, Section, render_page
from roadload.report._sections import channels_section, input_section, job_section, loads_section

__all__ = ["Grid", "Section", "build_report", "damage_map_page", "channels_section", "comfort_section", "input_section",
           "job_section", "kc_section", "loads_section", "rainflow_section", "read_results", "render_page",
           "write_damage_map_report", "write_report"]
