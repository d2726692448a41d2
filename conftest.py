"""The test suite's root: notebooks executed by nbmake run in quick mode (fahp.paths.QUICK), marked slow.

Their kernels inherit this environment. Notebook 07's placements and the samples of the
sweeps (notebooks 08, 11) are then smaller and asserted equal to the committed CSV rows,
every other table is checked against the committed file (``fahp.paths.write_result``), and
no figure or table is rewritten; ``python -m fahp reproduce`` runs the notebooks in full mode.
"""

import os

import pytest

os.environ.setdefault("FAHP_QUICK", "1")


def pytest_collection_modifyitems(items):
    """Every notebook run is ``slow``: ``python -m pytest -m "not slow"`` runs the unit tests alone."""
    for item in items:
        if item.path.suffix == ".ipynb":
            item.add_marker(pytest.mark.slow)
