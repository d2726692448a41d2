"""Where the project's data, results and figures live.

Resolved from the package's own location, never from the current directory:
nbmake runs each notebook from its own folder, and ``python -m fahp`` may be
started anywhere. Set ``FAHP_ROOT`` to write into another checkout.
"""

from __future__ import annotations

import os
from pathlib import Path

__all__ = ["ROOT", "DATA", "PAPER", "RESULTS", "WORLDS", "FIGURES", "NOTEBOOKS", "QUICK", "relative", "write_result"]

ROOT = Path(os.environ.get("FAHP_ROOT", Path(__file__).resolve().parents[1]))
DATA = ROOT / "data"
PAPER = DATA / "paper"
RESULTS = DATA / "results"
WORLDS = DATA / "worlds"
FIGURES = ROOT / "figures"
NOTEBOOKS = ROOT / "notebooks"

#: Quick mode, set by the test suite (the root ``conftest.py``) for the notebooks it
#: executes with nbmake: the placements of notebook 07 and the sweeps' samples (notebooks
#: 08, 11) are smaller, every table a notebook makes is checked against the committed one
#: instead of rewriting it (:func:`write_result`), and no figure is written.
#: ``python -m fahp reproduce`` runs the notebooks in full mode.
QUICK = os.environ.get("FAHP_QUICK", "") == "1"


def relative(path) -> str:
    """``path`` relative to the project root, for messages free of machine paths."""
    p = Path(path).resolve()
    try:
        return p.relative_to(ROOT).as_posix()
    except ValueError:
        return p.name


def write_result(path, text: str) -> str:
    """Write ``text`` as the committed table ``path``, or in quick mode check it against the file.

    Full mode writes a temporary file beside ``path`` and renames it over ``path``, so a reader
    never sees it half-written. Quick mode writes nothing: the unit tests read the committed tables
    while other workers execute the notebooks, and ``text`` must equal the committed file.

    Returns
    -------
    str
        ``path`` relative to the project root.

    Raises
    ------
    AssertionError
        In quick mode, if ``text`` differs from the file at ``path`` (or there is none).
    """
    path = Path(path)
    if QUICK:
        committed = path.read_text(encoding="utf-8") if path.exists() else None
        assert committed == text, f"{relative(path)} differs from what the notebook computes"
        return relative(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_text(text, encoding="utf-8")
    os.replace(tmp, path)
    return relative(path)
