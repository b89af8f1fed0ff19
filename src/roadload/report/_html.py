"""The self-contained HTML page: sections, tables, and the plotly.js charts embedded once.

Nothing on the page comes from a network: the style, plotly.js (the bundle the installed plotly
package ships, ``plotly.offline.get_plotlyjs()``) and every chart's data are inline. The page is a
pure function of its sections, so the same results folder always gives the same bytes.
"""

from __future__ import annotations

import html
import json
from dataclasses import dataclass, field

from roadload.report._charts import Chart


@dataclass(frozen=True)
class Grid:
    """Charts side by side (two columns on a laptop screen, one on a narrow one).

    Parameters
    ----------
    charts : tuple of Chart
        The charts, in reading order.
    """

    charts: tuple[Chart, ...]


@dataclass
class Section:
    """A report section: an anchor id, a heading and its blocks (HTML text, charts or grids).

    Parameters
    ----------
    id : str
        Anchor id of the section in the page (unique).
    title : str
        Heading of the section.
    blocks : list
        The contents in order: HTML text (str), charts (``Chart``) or :class:`Grid` objects.
    """

    id: str
    title: str
    blocks: list = field(default_factory=list)

    def charts(self) -> list[Chart]:
        found = []
        for block in self.blocks:
            if isinstance(block, Chart):
                found.append(block)
            elif isinstance(block, Grid):
                found.extend(block.charts)
        return found


_STYLE = """
:root{--accent:#1f4e79}
*{box-sizing:border-box}
body{font-family:system-ui,-apple-system,"Segoe UI",Roboto,sans-serif;margin:0;color:#222;line-height:1.45;
background:#f4f6f8}
main{max-width:1240px;margin:0 auto;padding:1rem 1.5rem 3rem}
header{background:var(--accent);color:#fff;padding:1rem 1.5rem}
header h1{margin:0 auto;max-width:1240px;font-size:1.5rem}
header p{margin:.2rem auto 0;max-width:1240px;opacity:.85;font-size:.9rem}
nav{position:sticky;top:0;z-index:10;background:#fff;border-bottom:1px solid #d5dbe1}
nav ul{list-style:none;margin:0 auto;padding:.4rem 1.5rem;max-width:1240px;display:flex;flex-wrap:wrap;gap:.3rem 1.2rem}
nav a{color:var(--accent);text-decoration:none;font-size:.9rem}
nav a:hover{text-decoration:underline}
section{scroll-margin-top:2.6rem;background:#fff;border:1px solid #d5dbe1;border-radius:6px;
padding:.6rem 1.2rem 1rem;margin:1rem 0}
h2{font-size:1.25rem;color:var(--accent);margin:.4rem 0 .6rem}
h3{font-size:1.05rem;margin:1rem 0 .4rem}
p.note{font-size:.88rem;color:#555;margin:.3rem 0}
table{border-collapse:collapse;font-size:.88rem;margin:.4rem 0 .8rem}
td,th{border:1px solid #d0d0d0;padding:.2rem .6rem;text-align:right;font-variant-numeric:tabular-nums}
th{background:#eef3f8;font-weight:600}
td:first-child,th:first-child{text-align:left}
td.text,th.text{text-align:left}
.tables{display:flex;flex-wrap:wrap;gap:0 2rem;align-items:flex-start}
.wide{overflow-x:auto;max-width:100%}
figure{margin:.6rem 0}
figcaption{font-size:.85rem;color:#555;margin-top:.2rem}
.grid{display:grid;grid-template-columns:repeat(auto-fit,minmax(520px,1fr));gap:.4rem 1.2rem}
.verdict{display:inline-block;padding:.05rem .5rem;border-radius:3px;font-weight:600}
.v-below{background:#e3f1e4;color:#1b5e20}.v-caution{background:#fff3d6;color:#8a5a00}
.v-above{background:#fbe1e1;color:#9b1c1c}
pre{background:#f6f6f6;padding:.6rem;font-size:.78rem;overflow-x:auto;max-height:30rem}
details summary{cursor:pointer;color:var(--accent)}
"""

_CONFIG = {"displaylogo": False, "responsive": True,
           "toImageButtonOptions": {"format": "png", "scale": 2}}

# One script draws every chart from the JSON block; a chart that fails is reported on the console
# (which the browser test reads) rather than silently left blank.
_INIT = """
(function(){
  var specs = JSON.parse(document.getElementById('roadload-charts').textContent);
  var config = %s;
  Object.keys(specs).forEach(function(id){
    var spec = specs[id];
    Plotly.newPlot(id, spec.data, spec.layout, config).catch(function(err){
      console.error('roadload: chart ' + id + ' failed: ' + err);
    });
  });
})();
"""


def render_page(title: str, subtitle: str, sections: list[Section], plotly_js: str | None) -> str:
    """The whole page. ``plotly_js`` is the plotly.js source (needed when any section has charts).

    Parameters
    ----------
    title : str
        Page title and heading.
    subtitle : str
        Line under the heading.
    sections : list of Section
        The sections, in page order; their chart ids must be unique.
    plotly_js : str or None
        Source of plotly.js embedded in the page (the page works offline); needed when a section has
        charts.
    """
    charts = {chart.id: chart.spec() for section in sections for chart in section.charts()}
    if len(charts) != sum(len(s.charts()) for s in sections):
        raise ValueError("chart ids must be unique within a report")
    parts = [
        "<!DOCTYPE html>",
        '<html lang="en"><head><meta charset="utf-8">',
        '<meta name="viewport" content="width=device-width, initial-scale=1">',
        f"<title>{html.escape(title)}</title>",
        f"<style>{_STYLE}</style>",
    ]
    if charts:
        if plotly_js is None:
            raise ValueError("the page has charts but no plotly.js source was given")
        parts.append(f"<script>{plotly_js}</script>")
    parts.append("</head><body>")
    parts.append(f"<header><h1>{html.escape(title)}</h1><p>{html.escape(subtitle)}</p></header>")
    parts.append("<nav><ul>" + "".join(f'<li><a href="#{s.id}">{html.escape(s.title)}</a></li>' for s in sections)
                 + "</ul></nav><main>")
    for section in sections:
        parts.append(f'<section id="{section.id}"><h2>{html.escape(section.title)}</h2>')
        parts.extend(_block(block) for block in section.blocks)
        parts.append("</section>")
    parts.append("</main>")
    if charts:
        payload = json.dumps(charts, sort_keys=True, separators=(",", ":"), allow_nan=False)
        payload = payload.replace("</", "<\\/")  # no '</script>' inside the JSON block
        parts.append(f'<script type="application/json" id="roadload-charts">{payload}</script>')
        parts.append("<script>" + _INIT % json.dumps(_CONFIG, sort_keys=True) + "</script>")
    parts.append("</body></html>")
    return "\n".join(parts) + "\n"


def _block(block) -> str:
    if isinstance(block, str):
        return block
    if isinstance(block, Chart):
        return _figure(block)
    if isinstance(block, Grid):
        return '<div class="grid">' + "".join(_figure(c) for c in block.charts) + "</div>"
    raise TypeError(f"unknown report block {type(block).__name__}")


def _figure(chart: Chart) -> str:
    caption = f"<figcaption>{html.escape(chart.caption)}</figcaption>" if chart.caption else ""
    return f'<figure><div class="plot" id="{html.escape(chart.id)}"></div>{caption}</figure>'


def table(header: list[str], rows: list[list], *, caption: str = "") -> str:
    """An HTML table; floats with 5 significant digits, strings left-aligned."""
    first = rows[0] if rows else []
    text_columns = {i for i, v in enumerate(first) if isinstance(v, (str, Raw))}
    head = "".join(f'<th class="text">{html.escape(h)}</th>' if i in text_columns else f"<th>{html.escape(h)}</th>"
                   for i, h in enumerate(header))
    body = []
    for row in rows:
        cells = []
        for value in row:
            if isinstance(value, Raw):
                cells.append(f"<td class=\"text\">{value.html}</td>")
            elif isinstance(value, str):
                cells.append(f'<td class="text">{html.escape(value)}</td>')
            else:
                cells.append(f"<td>{html.escape(fmt(value))}</td>")
        body.append("<tr>" + "".join(cells) + "</tr>")
    cap = f"<caption>{html.escape(caption)}</caption>" if caption else ""
    return f"<table>{cap}<thead><tr>{head}</tr></thead><tbody>{''.join(body)}</tbody></table>"


@dataclass(frozen=True)
class Raw:
    """Already-escaped HTML for a table cell."""

    html: str


def fmt(value) -> str:
    """Numbers for tables: 5 significant digits; booleans yes/no; None empty."""
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        text = f"{value:.5g}"
        if "e+" in text and abs(value) < 1e9:  # 200000, not 2e+05
            text = f"{value:.0f}"
        return text
    if isinstance(value, (list, tuple)):
        return ", ".join(fmt(v) for v in value)
    return "" if value is None else str(value)


def note(text: str) -> str:
    return f'<p class="note">{html.escape(text)}</p>'


def verdict(word: str, text: str | None = None) -> Raw:
    """A coloured verdict badge ('below', 'caution', 'above')."""
    return Raw(f'<span class="verdict v-{html.escape(word)}">{html.escape(text or word)}</span>')
