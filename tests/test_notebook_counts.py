"""The steep-turn counts the committed notebooks print are the CSVs' (one definition, one function).

Notebooks 05 and 06 print the factory's seed-0 runs beside the paper's Table 8, notebook 07 the same
runs from ``table8.csv``; each must show the count ``table8_placements.csv``, ``table8.csv`` and the
navigation JSONs carry. The tables are read from the outputs as committed (their HTML form).
"""

from __future__ import annotations

import json
from html.parser import HTMLParser

import nbformat
import pandas as pd
import pytest

from fahp import paths

NOTEBOOKS = paths.ROOT / "notebooks"


class _Tables(HTMLParser):
    """Every ``<table>`` of an HTML output as rows of cell texts (header rows included)."""

    def __init__(self):
        super().__init__()
        self.tables, self._row, self._cell = [], None, None

    def handle_starttag(self, tag, attrs):
        if tag == "table":
            self.tables.append([])
        elif tag == "tr":
            self._row = []
        elif tag in ("td", "th") and self._row is not None:
            self._cell = ""

    def handle_data(self, data):
        if self._cell is not None:
            self._cell += data

    def handle_endtag(self, tag):
        if tag in ("td", "th") and self._cell is not None:
            self._row.append(self._cell.strip())
            self._cell = None
        elif tag == "tr" and self._row is not None:
            self.tables[-1].append(self._row)
            self._row = None


def printed_column(notebook: str, source_has: str, column: str) -> dict:
    """``{row label: text}`` of ``column`` in the HTML table printed by the cell whose source has ``source_has``."""
    nb = nbformat.read(NOTEBOOKS / notebook, as_version=4)
    cells = [c for c in nb.cells if c.cell_type == "code" and source_has in c.source]
    assert len(cells) == 1, f"{notebook}: {len(cells)} cells contain {source_has!r}"
    html = [o["data"]["text/html"] for o in cells[0].outputs if "text/html" in o.get("data", {})]
    assert html, f"{notebook}: the cell printed no table"
    parser = _Tables()
    parser.feed(html[0])
    rows = parser.tables[0]
    header = next(r for r in rows if column in r)  # its first cell is the index's (blank)
    k = header.index(column)
    body = [r for r in rows[rows.index(header) + 1:] if len(r) == len(header) and r[0] and r[k]]  # not the index name
    return {r[0]: r[k] for r in body}


def _seed0() -> pd.Series:
    t = pd.read_csv(paths.RESULTS / "table8_placements.csv")
    t = t[(t.world == "factory") & (t.seed == 0)]
    return t.set_index("method").steep_turns


@pytest.mark.parametrize("notebook", ["05-ahp-navigation.ipynb", "06-fahp-navigation.ipynb"])
def test_navigation_notebooks_print_the_csvs_steep_turns(notebook):
    printed = printed_column(notebook, "metrics.path_metrics(world", "steep_turns")
    assert len(printed) == 2
    seed0 = _seed0()
    for method, text in printed.items():
        count = int(float(text))
        assert count == seed0[method], (notebook, method)
        with open(paths.RESULTS / f"navigation_{method.lower()}.json") as f:
            assert json.load(f)["steep_turns"] == count, (notebook, method)


def test_comparison_notebook_prints_table8s_steep_turns():
    printed = printed_column("07-comparison.ipynb", "ours8 = t8", "steep_turns")
    t8 = pd.read_csv(paths.RESULTS / "table8.csv").set_index("method").ideal_steep_turns
    seed0 = _seed0()
    assert set(printed) == set(t8.index)
    for method, text in printed.items():
        assert int(float(text)) == t8[method], method
        if method in seed0.index:
            assert t8[method] == seed0[method], method
