"""Readings of the paper's fuzzy AHP enumerated against its Table 7.

The paper's Section 4 leaves several choices open (notebook 02): the fuzzy number of an
equal-importance judgement and of the diagonal (Table 4, Eq. 19), the inverse in Eq. 22, and which
crisp matrix its MF_2 is. A *reading* is one choice of each: keyword values for
:func:`fahp.decision.fuzzy.fuzzify` and :func:`fahp.decision.fuzzy.extent_weights`, and one candidate
crisp matrix per Table 7 matrix. :func:`reading_errors` computes every combination's largest
absolute difference from the paper's table over its ``d`` (the table passed in as data); the options
are those ``fahp`` implements (:data:`FUZZIFY_OPTIONS`, :data:`EXTENT_OPTIONS`).
:func:`ceiling_search` widens the family (four normalisations of the extents, three weightings), and
:func:`overlap_gaps`, :func:`overlap_onset`, :func:`paper_onsets` and :func:`mf2_from_mf1` give the
structural reason no reading reaches Table 7 (notebook 02).
"""

from __future__ import annotations

import itertools
from typing import Mapping

import numpy as np
import pandas as pd

from ..decision import fuzzy

__all__ = ["FUZZIFY_OPTIONS", "EXTENT_OPTIONS", "readings", "reading_errors", "NORMALISATIONS", "WEIGHTINGS",
           "normalised_extents", "overlap_gaps", "gap_curve", "overlap_onset", "paper_onsets", "mf2_from_mf1", "ceiling_search"]

#: Keyword values of :func:`fahp.decision.fuzzy.fuzzify` that the paper's text allows.
FUZZIFY_OPTIONS = {"equal": ("table4", "both", "crisp"), "diagonal": ("crisp", "table4")}

#: Keyword values of :func:`fahp.decision.fuzzy.extent_weights` (Eq. 22's inverse).
EXTENT_OPTIONS = {"inverse": ("chang", "printed")}


def readings(fuzzify_options: Mapping = FUZZIFY_OPTIONS, extent_options: Mapping = EXTENT_OPTIONS) -> list[dict]:
    """Every combination of the options: ``[{"fuzzify": {...}, "extent": {...}}, ...]``.

    Parameters
    ----------
    fuzzify_options, extent_options : mapping
        ``{keyword: (value, ...)}`` for :func:`fahp.decision.fuzzy.fuzzify` and
        :func:`fahp.decision.fuzzy.extent_weights`; the Cartesian product is taken,
        keywords in the given order.
    """
    out = []
    fk, ek = list(fuzzify_options), list(extent_options)
    for fv in itertools.product(*(fuzzify_options[k] for k in fk)):
        for ev in itertools.product(*(extent_options[k] for k in ek)):
            out.append({"fuzzify": dict(zip(fk, fv)), "extent": dict(zip(ek, ev))})
    return out


def _max_diff(rm, paper_rows: pd.DataFrame, reading: dict) -> float:
    """Largest |w_ours - w_paper| of one crisp matrix under one reading over the paper's d; inf if undefined."""
    worst = 0.0
    cols = [c for c in paper_rows.columns if c.startswith("w")]
    for _, row in paper_rows.iterrows():
        try:
            mf = fuzzy.fuzzify(rm, float(row["d"]), **reading["fuzzify"])
            w = fuzzy.extent_weights(mf, **reading["extent"])
        except ValueError:  # d too large for a judgement of this matrix: the reading does not apply
            return float("inf")
        worst = max(worst, float(np.max(np.abs(w - row[cols].to_numpy(dtype=float)))))
    return worst


def reading_errors(candidates: Mapping[str, Mapping[str, object]], paper: pd.DataFrame,
                   fuzzify_options: Mapping = FUZZIFY_OPTIONS, extent_options: Mapping = EXTENT_OPTIONS) -> pd.DataFrame:
    """Every reading's largest difference from a Table-7-shaped table.

    Parameters
    ----------
    candidates : mapping
        ``{table_matrix: {candidate_name: crisp matrix}}``, e.g.
        ``{"MF_1": {"RM_dist": RM_DIST}, "MF_2": {"RM_safety": RM_SAFETY}}``:
        the crisp matrices each of the table's matrices may have come from.
    paper : DataFrame
        Columns ``d, matrix, w1, ..., wn`` (the paper's Table 7).
    fuzzify_options, extent_options : mapping
        See :func:`readings`.

    Returns
    -------
    DataFrame
        One row per reading x choice of candidates, sorted by ``max_abs_diff``
        (ties by the sum of the matrices' differences, then in enumeration
        order): the option columns, one
        ``<matrix>`` column naming the candidate and one ``<matrix> max|diff|``
        per table matrix, and ``max_abs_diff`` (the largest over the
        matrices; ``inf`` if the reading is undefined at one of the ``d``).
        Its length is the number of readings enumerated.

    Raises
    ------
    ValueError
        If a matrix of ``candidates`` is absent from ``paper`` or has no candidate.
    """
    names = list(candidates)
    for name in names:
        if name not in set(paper["matrix"]):
            raise ValueError(f"matrix {name!r} is not in the paper's table")
        if not candidates[name]:
            raise ValueError(f"matrix {name!r} has no candidate crisp matrix")
    rows = []
    for reading in readings(fuzzify_options, extent_options):
        # A matrix's error depends only on its own candidate: compute each once.
        err = {name: {c: _max_diff(rm, paper[paper["matrix"] == name], reading)
                      for c, rm in candidates[name].items()} for name in names}
        for choice in itertools.product(*(candidates[n] for n in names)):
            row = {**reading["fuzzify"], **reading["extent"]}
            for name, c in zip(names, choice):
                row[name] = c
                row[f"{name} max|diff|"] = err[name][c]
            row["max_abs_diff"] = max(err[n][c] for n, c in zip(names, choice))
            row["_sum"] = sum(err[n][c] for n, c in zip(names, choice))
            rows.append(row)
    t = pd.DataFrame(rows).sort_values(["max_abs_diff", "_sum"], kind="stable")
    return t.drop(columns="_sum").reset_index(drop=True)


# --- Table 7's ceiling: why no reading of Eqs. 19-28 reaches it (notebook 02) ------------------------

#: How a row sum of fuzzy judgements becomes a synthetic extent: ``"chang"`` (Eq. 22 with Chang's fuzzy
#: inverse of the grand total, the model's), ``"printed"`` (Eq. 22 as printed, ``(1/l, 1/m, 1/u)``,
#: its components sorted), ``"crisp"`` (each component over the total's middle value) and
#: ``"wang-elhag"`` (Wang & Elhag 2006's normalised extents, ``l_i / (l_i + sum_{k != i} u_k)``,
#: ``m_i / sum m``, ``u_i / (u_i + sum_{k != i} l_k)``).
NORMALISATIONS = ("chang", "printed", "crisp", "wang-elhag")

#: How the objective weights come from the extents in :func:`ceiling_search`: Chang's possibility
#: (Eqs. 23-28), the extents' centroids normalised, or Buckley's geometric mean (on the matrix itself).
WEIGHTINGS = ("possibility", "centroid", "buckley")


def normalised_extents(mf, normalisation: str = "chang") -> np.ndarray:
    """Synthetic extents ``(l, m, u)`` of a fuzzy judgement matrix under one of :data:`NORMALISATIONS`
    (shape (n, 3), each row sorted)."""
    if normalisation not in NORMALISATIONS:
        raise ValueError(f"normalisation must be one of {NORMALISATIONS}, got {normalisation!r}")
    if normalisation in ("chang", "printed"):  # Eq. 22, with Chang's inverse or as printed
        return np.sort(fuzzy.synthetic_extents(mf, inverse=normalisation), axis=1)
    rows = fuzzy.check_fuzzy_matrix(mf).sum(axis=1)
    if normalisation == "crisp":
        s = rows / rows.sum(axis=0)[1]
    else:
        l, m, u = rows.T
        s = np.column_stack((l / (l + (u.sum() - u)), m / m.sum(), u / (u + (l.sum() - l))))
    return np.sort(s, axis=1)


def overlap_gaps(rm, d: float, normalisation: str = "chang", **fuzzify_kw) -> np.ndarray:
    """``l_best - u_j`` for every objective j: the gap between the extent with the largest middle value
    and j's (0 for the best). A positive gap means the two do not overlap, so any possibility-based
    weighting (Eq. 24: ``V(S_j >= S_best) = 0`` when ``l_best >= u_j``) gives j the weight 0."""
    s = normalised_extents(fuzzy.fuzzify(rm, d, **fuzzify_kw), normalisation)
    best = int(np.argmax(s[:, 1]))
    gaps = s[best, 0] - s[:, 2]
    gaps[best] = 0.0
    return gaps


def gap_curve(rm, objective: int, normalisation: str, ds, **fuzzify_kw) -> np.ndarray:
    """:func:`overlap_gaps` of ``objective`` at each ``d`` of ``ds``; NaN where ``d`` leaves the
    fuzzification's range (a lower bound ``a - d`` of a judgement would not be positive)."""
    out = np.full(len(ds), np.nan)
    for k, d in enumerate(ds):
        try:
            out[k] = overlap_gaps(rm, float(d), normalisation, **fuzzify_kw)[objective]
        except ValueError:
            break
    return out


def overlap_onset(rm, objective: int, normalisation: str = "chang", grid=None, **fuzzify_kw) -> float:
    """The smallest ``d`` of ``grid`` (default 0.50 to 3.00 in steps of 0.01) at which objective
    ``objective`` (0-based) overlaps the best extent, i.e. may get a weight; NaN if it never does
    (or ``d`` leaves the fuzzification's range first)."""
    grid = np.round(np.arange(0.5, 3.0001, 0.01), 2) if grid is None else np.asarray(grid, dtype=float)
    overlaps = np.flatnonzero(gap_curve(rm, objective, normalisation, grid, **fuzzify_kw) < 0)  # NaN: False
    return float(grid[overlaps[0]]) if overlaps.size else float("nan")


def paper_onsets(paper: pd.DataFrame, matrix: str) -> dict:
    """``{objective: (last d with weight 0, first d with weight > 0)}`` of one matrix of a Table-7-shaped
    table: the bracket in which the paper's extents begin to overlap (NaN where the weight is never 0 or
    never positive)."""
    t = paper[paper["matrix"] == matrix].sort_values("d")
    out = {}
    for k, col in enumerate(c for c in t.columns if c.startswith("w")):
        zero, pos = t.loc[t[col] == 0, "d"], t.loc[t[col] > 0, "d"]
        first = float(pos.min()) if len(pos) else float("nan")
        before = zero[zero < first] if len(pos) else zero
        out[k] = (float(before.max()) if len(before) else float("nan"), first)
    return out


def mf2_from_mf1(paper: pd.DataFrame) -> pd.DataFrame:
    """The paper's MF_2 row beside ``(mean(w2, w3), mean(w2, w3), w1)`` of its MF_1 row at each d, and
    whether they agree to the printed two decimals (an observation of the table, not of a method)."""
    a = paper[paper["matrix"] == "MF_1"].set_index("d")
    b = paper[paper["matrix"] == "MF_2"].set_index("d")
    mean = (a["w2"] + a["w3"]) / 2
    derived = pd.DataFrame({"w1": mean, "w2": mean, "w3": a["w1"]})
    out = pd.concat({"MF_2 printed": b[["w1", "w2", "w3"]], "from MF_1": derived.round(2)}, axis=1)
    out[("agree", "")] = (np.abs(b[["w1", "w2", "w3"]].to_numpy() - derived.to_numpy()) <= 0.005 + 1e-9).all(axis=1)
    return out


def _ceiling_weights(mf, normalisation: str, weighting: str) -> np.ndarray:
    if weighting == "buckley":
        return fuzzy.buckley_weights(mf)
    s = normalised_extents(mf, normalisation)
    if weighting == "centroid":
        c = s.mean(axis=1)
        return c / c.sum()
    return fuzzy.possibility_weights(s)


def ceiling_search(candidates: Mapping[str, object], paper: pd.DataFrame,
                   fuzzify_options: Mapping = FUZZIFY_OPTIONS) -> pd.DataFrame:
    """Every reading of a wider family against a Table-7-shaped table: the fuzzification options
    (:data:`FUZZIFY_OPTIONS`) × :data:`NORMALISATIONS` × :data:`WEIGHTINGS` (Buckley's taken once per
    fuzzification, as it uses no extents): 6 × 4 × 2 + 6 = 54 readings by default.

    Parameters
    ----------
    candidates : mapping
        ``{table_matrix: crisp matrix}``, e.g. ``{"MF_1": RM_DIST, "MF_2": RM_SAFETY}``.
    paper : DataFrame
        Columns ``d, matrix, w1, ..., wn``.

    Returns
    -------
    DataFrame
        One row per reading, closest first: ``equal, diagonal, normalisation, weighting``, one
        ``<matrix> max|diff|`` per matrix and ``max_abs_diff``.
    """
    keys = list(fuzzify_options)
    rows = []
    for fv in itertools.product(*(fuzzify_options[k] for k in keys)):
        fk = dict(zip(keys, fv))
        combos = [(n, w) for w in WEIGHTINGS if w != "buckley" for n in NORMALISATIONS] + [("-", "buckley")]
        for normalisation, weighting in combos:
            row = {**fk, "normalisation": normalisation, "weighting": weighting}
            for name, rm in candidates.items():
                worst = 0.0
                for _, p in paper[paper["matrix"] == name].iterrows():
                    try:
                        w = _ceiling_weights(fuzzy.fuzzify(rm, float(p["d"]), **fk), normalisation, weighting)
                    except ValueError:
                        worst = float("inf")
                        break
                    worst = max(worst, float(np.max(np.abs(w - p[["w1", "w2", "w3"]].to_numpy(dtype=float)))))
                row[f"{name} max|diff|"] = worst
            row["max_abs_diff"] = max(row[f"{n} max|diff|"] for n in candidates)
            rows.append(row)
    return pd.DataFrame(rows).sort_values("max_abs_diff", kind="stable").reset_index(drop=True)
