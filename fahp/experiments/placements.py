"""Table 8 and the paper's claims over many seeded placements of people and boxes.

The paper judges its methods on one placement. :func:`run_placements` runs
every method on ``world_fn(seed)`` for many seeds, one row per method and
placement; :func:`summarise` gives the success fraction and the median and
interquartile range of each measure; :func:`claims` checks each claim of
Sections 6.1-6.3 (:data:`CLAIMS`) on every placement and reports the fraction
where it holds, with a 95 % interval. A claim holds on a placement only if
every run it names reached and the inequality holds (by more than
``min_difference``; :data:`LENGTH_TIE` makes differences up to 1 cm ties). A
miss is not a loss of the property: :func:`claims` gives the fraction among the
placements where every named run reached (the verdict) beside the unconditional
one, and :func:`reach_rows` compares how often the runs of each pair reach.
"""

from __future__ import annotations

from functools import partial
from typing import Callable, Iterable, Mapping, NamedTuple

import numpy as np
import pandas as pd
from scipy import stats

from .. import validate
from ..sim.judge import check_path
from ..sim.shapes import World
from . import metrics
from .parallel import ordered_map

__all__ = ["difference_interval", "MEASURES", "SAFETY_MEASURE", "SAFER_LARGER", "JUDGEABLE", "LENGTH_TIE", "PAPER_METHODS", "Claim", "CLAIMS", "CI_SEED", "run_placements",
           "summarise", "claim_verdicts", "holds_interval", "claims", "reach_rows", "CLAIM_COLUMNS"]

#: Columns of :func:`run_placements` summarised by :func:`summarise`; units in the name.
MEASURES = ("distance_m", "safety_score", "min_clearance_m", "mean_clearance_m", "near_fraction", "steep_turns")

#: The primary measure that "safer" compares, declared before the verdicts were read (docs/metrics.md):
#: the share of the path within 0.5 m of an obstacle, its exposure along the whole way; the minimum
#: clearance, one point of the path, and the others are shown beside it.
SAFETY_MEASURE = "near_fraction"

#: Whether a larger value of each measure a "safer" claim may compare is safer.
SAFER_LARGER = {"near_fraction": False, "min_clearance_m": True, "mean_clearance_m": True, "safety_score": True}

#: ``min_difference`` of notebook 07 and data/results/claims.csv: a run is shorter or safer only by more
#: than 1 cm of distance or minimum clearance, or one percentage point of the near fraction; steep turns
#: (counts) compare strictly.
LENGTH_TIE = {"distance_m": 0.01, "min_clearance_m": 0.01, "near_fraction": 0.01}

#: A claim whose named runs did not all reach on more than this share of the placements cannot be judged.
JUDGEABLE = 0.5

#: The methods of the paper's Table 8: "shortest", "safest" and "most" compare among these.
PAPER_METHODS = ("AHP_dist", "AHP_safety", "FAHP_dist", "FAHP_safety", "APF")

#: Seed of the bootstrap resampling in :func:`holds_interval`.
CI_SEED = 0


class Claim(NamedTuple):
    """A claim "``subject`` is better than every one of ``others`` in ``measure``".

    ``measure`` is a column of :func:`run_placements` or ``"safety"`` (the
    measure passed to :func:`claims` as ``safety``, better in the direction of
    :data:`SAFER_LARGER`); ``larger`` says whether a larger value is better for
    any other measure.
    """

    claim: str
    subject: str
    others: tuple[str, ...]
    measure: str
    larger: bool


def _best(subject: str, measure: str, larger: bool, text: str) -> Claim:
    return Claim(text, subject, tuple(m for m in PAPER_METHODS if m != subject), measure, larger)


#: The claims of Sections 6.1–6.3 (and the text under Table 8), in the paper's order.
CLAIMS = (
    Claim("AHP_dist travels shorter than AHP_safety", "AHP_dist", ("AHP_safety",), "distance_m", False),
    Claim("AHP_safety is safer than AHP_dist", "AHP_safety", ("AHP_dist",), "safety", True),
    Claim("FAHP_dist travels shorter than FAHP_safety", "FAHP_dist", ("FAHP_safety",), "distance_m", False),
    Claim("FAHP_safety is safer than FAHP_dist", "FAHP_safety", ("FAHP_dist",), "safety", True),
    Claim("FAHP_dist travels shorter than AHP_dist", "FAHP_dist", ("AHP_dist",), "distance_m", False),
    Claim("FAHP_safety is safer than AHP_safety", "FAHP_safety", ("AHP_safety",), "safety", True),
    Claim("FAHP_safety travels shorter than AHP_safety", "FAHP_safety", ("AHP_safety",), "distance_m", False),
    _best("FAHP_dist", "distance_m", False, "FAHP_dist travels shortest"),
    _best("FAHP_safety", "safety", True, "FAHP_safety is safest"),
    _best("APF", "steep_turns", True, "APF makes the most steep turns"),
)


def run_placements(world_fn: Callable[[int], World], seeds: Iterable[int],
                   runners: Mapping[str, Callable[[World], object]],
                   threshold_deg: float = metrics.STEEP_TURN_DEG, processes: int = 1,
                   scheduler: str | None = None) -> pd.DataFrame:
    """Every method on every placement: one row per method x placement.

    Parameters
    ----------
    world_fn : callable
        ``world_fn(seed) -> World``, the world with its people and boxes
        placed by ``seed``.
    seeds : iterable of int
    runners : mapping
        ``{method_name: run}``, ``run(world)`` returning a navigation result
        with ``path``, ``status``, ``subgoal_safety`` and ``sm_max``.
    threshold_deg : float
        [deg] steep-turn threshold; heading changes are taken over one
        sensing range of arc length, as in :func:`fahp.experiments.metrics.result_dict`.
    processes : int
        Worker processes (forked, so ``world_fn`` and ``runners`` may be
        closures); 1 runs in this process. Each (placement, method) run is
        one task and the rows are put back in task order, so the table is
        the same whatever the number of workers.
    scheduler : None or str
        ``"local"`` or ``"tcp://HOST:PORT"`` runs the tasks on Dask
        (:func:`fahp.experiments.parallel.ordered_map`); the table is the same.

    Returns
    -------
    DataFrame
        Columns ``world, seed, method, status, reached, collision`` and :data:`MEASURES`
        (floats rounded to 1e-9, so a CSV is stable across platforms), rows
        by seed in the order given, then method in the order of ``runners``.
        The measures are those of the path travelled, also when it did not reach.

    Raises
    ------
    ValueError
        If ``processes`` is not a positive integer.
    fahp.sim.judge.CollisionError
        If a run that did not end in a ``"collision"`` comes closer to an obstacle than the robot's
        radius (a bug of the simulation, not an outcome).
    """
    processes = validate.integer(processes, "processes", minimum=1)
    tasks = [(int(seed), name) for seed in seeds for name in runners]
    rows = ordered_map(partial(_row, world_fn=world_fn, runners=runners, threshold_deg=threshold_deg), tasks,
                       processes, scheduler=scheduler)
    return pd.DataFrame(rows, columns=["world", "seed", "method", "status", "reached", "collision", *MEASURES])


def _row(task, world_fn, runners, threshold_deg) -> dict:
    """One (seed, method) run -> one row of :func:`run_placements`."""
    seed, name = task
    world = world_fn(seed)
    r = runners[name](world)
    if r.contact is None:
        check_path(world, np.asarray(r.path)[:, :2], world.robot.radius)
    m = metrics.path_metrics(world, r.path, r.subgoal_safety, r.sm_max, threshold_deg)
    return {
        "world": world.name, "seed": seed, "method": name, "status": r.status,
        "reached": r.status == "reached", "collision": r.contact is not None,
        "distance_m": round(m.distance, 9),
        "safety_score": round(m.safety_score, 9) if np.isfinite(m.safety_score) else np.nan,
        "min_clearance_m": round(m.min_clearance, 9),
        "mean_clearance_m": round(m.mean_clearance, 9),
        "near_fraction": round(m.near_fraction, 9),
        "steep_turns": m.steep_turns,
    }


def summarise(df: pd.DataFrame) -> pd.DataFrame:
    """Per world and method: success fraction, and median and IQR of each measure over the runs that reached.

    Parameters
    ----------
    df : DataFrame
        Rows of :func:`run_placements`.

    Returns
    -------
    DataFrame
        Index ``(world, method)`` in the order of first appearance; columns
        ``n`` (placements), ``reached`` (count), ``success_fraction``, then
        for each of :data:`MEASURES` ``<measure>_median``, ``<measure>_q25``
        and ``<measure>_q75`` (the interquartile range is ``q75 - q25``).
        Medians are over reached runs only, NaN if none reached.
    """
    _check_columns(df, ("world", "method", "reached", *MEASURES))
    out = {}
    for key, g in df.groupby(["world", "method"], sort=False):
        ok = g[g["reached"].astype(bool)]
        row = {"n": len(g), "reached": len(ok), "success_fraction": len(ok) / len(g)}
        for col in MEASURES:
            v = ok[col].astype(float).dropna()
            q = np.quantile(v, [0.5, 0.25, 0.75]) if len(v) else [np.nan] * 3
            row |= {f"{col}_median": q[0], f"{col}_q25": q[1], f"{col}_q75": q[2]}
        out[key] = row
    t = pd.DataFrame.from_dict(out, orient="index")
    t.index.names = ["world", "method"]
    return t


def _check_columns(df: pd.DataFrame, cols) -> None:
    missing = [c for c in cols if c not in df.columns]
    if missing:
        raise ValueError(f"placements table lacks columns {missing}")


def claim_verdicts(df: pd.DataFrame, claim: Claim, safety: str = SAFETY_MEASURE,
                   min_difference: Mapping[str, float] | None = None) -> pd.Series:
    """Whether ``claim`` holds on each placement of one world.

    Parameters
    ----------
    df : DataFrame
        Rows of :func:`run_placements` for one world.
    claim : Claim
    safety : str
        The column a ``"safety"`` claim compares (larger is safer).
    min_difference : mapping, optional
        ``{column: margin}``: the subject must beat each other run by more
        than ``margin`` in that column; 0 (strictly better) for columns not given.

    Returns
    -------
    Series of bool, indexed by seed
        True where every run the claim names reached and the subject beats
        each of the others by more than the margin; False otherwise (also
        when one of them did not reach).

    Raises
    ------
    ValueError
        If a method the claim names is missing, or a (seed, method) pair repeats.
    """
    measure = safety if claim.measure == "safety" else claim.measure
    larger = SAFER_LARGER.get(measure, True) if claim.measure == "safety" else claim.larger
    _check_columns(df, ("seed", "method", "reached", measure))
    if df.duplicated(["seed", "method"]).any():
        raise ValueError("placements table has repeated (seed, method) rows; pass one world at a time")
    names = (claim.subject, *claim.others)
    missing = [m for m in names if m not in set(df["method"])]
    if missing:
        raise ValueError(f"claim {claim.claim!r} needs methods {missing}, absent from the table")
    value = df.pivot(index="seed", columns="method", values=measure).astype(float)
    reached = df.pivot(index="seed", columns="method", values="reached").astype(float).fillna(0).astype(bool)
    margin = validate.non_negative((min_difference or {}).get(measure, 0.0), f"min_difference for {measure!r}")
    s, o = value[claim.subject], value[list(claim.others)]
    better = o.lt(s - margin, axis=0) if larger else o.gt(s + margin, axis=0)
    return (better.all(axis=1) & reached[list(names)].all(axis=1)).rename(claim.claim)


def _cluster_bootstrap(values, groups, confidence: float, seed: int):
    """Percentile interval of the mean of ``values`` resampling the ``groups`` (9999 resamples, seeded);
    None when there is one group or every value is the same (no resample can move the mean)."""
    x = np.asarray(values, dtype=float)
    labels, inverse = np.unique(np.asarray(groups), return_inverse=True)
    n = len(labels)
    if n <= 1 or np.ptp(x) == 0:
        return None
    total, size = np.bincount(inverse, weights=x, minlength=n), np.bincount(inverse, minlength=n)
    pick = np.random.default_rng(seed).integers(0, n, (9999, n))
    boot = total[pick].sum(axis=1) / size[pick].sum(axis=1)
    a = (1 - confidence) / 2
    return float(np.quantile(boot, a)), float(np.quantile(boot, 1 - a))


def holds_interval(verdicts, confidence: float = 0.95, seed: int = CI_SEED, groups=None) -> tuple[float, float]:
    """95 % interval for the fraction of placements where a claim holds.

    A percentile bootstrap of the mean of the 0/1 verdicts
    (``scipy.stats.bootstrap``, 9999 resamples, ``random_state`` seeded by
    ``seed``); with ``groups`` (a label per verdict: placements whose runs
    ended alike), a cluster bootstrap that resamples the groups, so two
    placements that gave the same runs count as one trial. When every verdict
    is the same (fraction 0 or 1) every resample is too and the bootstrap
    interval collapses to a point, which would claim certainty from a finite
    sample; the Wilson score interval of the number of groups is returned
    instead, e.g. [0, 0.114] for 0 of 30. NaN for no verdicts.
    """
    x = np.asarray(verdicts, dtype=float)
    n = x.size
    if n == 0:
        return float("nan"), float("nan")
    p = x.mean()
    if groups is not None:
        n = len(np.unique(np.asarray(groups)))
        interval = _cluster_bootstrap(x, groups, confidence, seed)
        if interval is not None:
            return interval
    if p in (0.0, 1.0) or n == 1:
        z = stats.norm.ppf(0.5 + confidence / 2)
        centre, half = (p + z * z / (2 * n)), z * np.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
        lo, hi = (centre - half) / (1 + z * z / n), (centre + half) / (1 + z * z / n)
        return float(max(0.0, lo)), float(min(1.0, hi))
    res = stats.bootstrap((x,), np.mean, confidence_level=confidence, method="percentile",
                          random_state=np.random.default_rng(seed))
    return float(res.confidence_interval.low), float(res.confidence_interval.high)


#: Columns of :func:`claims` (and of data/results/claims.csv).
CLAIM_COLUMNS = ("world", "claim", "measure", "n", "n_both_reached", "subject_reached", "others_reached",
                 "holds_among_reached", "ci_low_reached", "ci_high_reached",
                 "holds_fraction", "ci_low", "ci_high", "n_unreached", "n_distinct", "judgeable")


def difference_interval(d, groups, confidence: float, seed: int = CI_SEED) -> tuple[float, float]:
    """95 % interval of the mean of paired differences ``d`` in {-1, 0, 1}: a cluster bootstrap over
    ``groups`` (as :func:`holds_interval`); when every difference is the same, that value widened by the
    Wilson bound of "0 of the groups" on each side (no resample can move it, a finite sample can)."""
    d = np.asarray(d, dtype=float)
    interval = _cluster_bootstrap(d, groups, confidence, seed)
    if interval is not None:
        return interval
    w = holds_interval(np.zeros(len(np.unique(np.asarray(groups)))), confidence)[1]
    return float(max(-1.0, d.mean() - w)), float(min(1.0, d.mean() + w))


def _outcome_groups(g: pd.DataFrame, names) -> pd.Series:
    """Per seed, a label of the named runs' outcomes (status, distance and clearance to the mm)."""
    named = g[g["method"].isin(names)]
    key = named.assign(d=named["distance_m"].round(3), c=named["min_clearance_m"].round(3)).pivot(
        index="seed", columns="method", values=["status", "d", "c"])
    return key.astype(str).agg("|".join, axis=1)


def claims(df: pd.DataFrame, claim_list: Iterable[Claim] = CLAIMS, safety: str = SAFETY_MEASURE,
           confidence: float = 0.95, min_difference: Mapping[str, float] | None = None) -> pd.DataFrame:
    """Each claim as the fraction of placements where it holds, per world, with its interval.

    Parameters
    ----------
    df : DataFrame
        Rows of :func:`run_placements` (one or several worlds).
    claim_list : iterable of Claim
        Default :data:`CLAIMS`; a claim naming a method absent from the
        table raises (see :func:`claim_verdicts`).
    safety : str
        Column that "safer" compares, default :data:`SAFETY_MEASURE`.
    confidence : float
    min_difference : mapping, optional
        Margins of :func:`claim_verdicts`.

    Returns
    -------
    DataFrame
        Columns :data:`CLAIM_COLUMNS`, a row per world and claim: ``n`` placements;
        ``n_both_reached`` of them where every run the claim names reached (``n_unreached`` the
        others), ``subject_reached`` where its subject did, ``others_reached`` where every other
        named run did; ``holds_among_reached`` the fraction of the ``n_both_reached`` where the
        property holds, with its interval ``ci_low_reached``, ``ci_high_reached`` (the verdict: a
        run that did not reach says nothing of the property; NaN if none reached), and
        ``holds_fraction``, ``ci_low``, ``ci_high`` the same over all ``n``, a miss counting as
        not holding (judging only where both reached is itself a selection: both are shown).
        ``n_distinct``: distinct outcomes of the named runs (placements whose runs ended
        alike, to the millimetre and the status, are one trial: the intervals are cluster
        bootstraps over these, not over ``n``); ``judgeable`` False when more than
        :data:`JUDGEABLE` of the placements are unreached.
    """
    _check_columns(df, ("world",))
    rows = []
    for world, g in df.groupby("world", sort=False):
        for c in claim_list:
            v = claim_verdicts(g, c, safety, min_difference)
            names = [c.subject, *c.others]
            reached = g[g["method"].isin(names)].pivot(index="seed", columns="method", values="reached")
            reached = reached.reindex(v.index).astype(float).fillna(0).astype(bool)
            ok = reached[names].all(axis=1)
            group = _outcome_groups(g, names).reindex(v.index)
            lo, hi = holds_interval(v.to_numpy(), confidence, groups=group.to_numpy())
            among = v[ok]
            lo_r, hi_r = holds_interval(among.to_numpy(), confidence, groups=group[ok].to_numpy())
            rows.append({"world": world, "claim": c.claim, "measure": safety if c.measure == "safety" else c.measure,
                         "n": int(v.size), "n_both_reached": int(ok.sum()),
                         "subject_reached": int(reached[c.subject].sum()),
                         "others_reached": int(reached[list(c.others)].all(axis=1).sum()),
                         "holds_among_reached": float(among.mean()) if len(among) else float("nan"),
                         "ci_low_reached": lo_r, "ci_high_reached": hi_r,
                         "holds_fraction": float(v.mean()), "ci_low": lo, "ci_high": hi,
                         "n_unreached": int((~ok).sum()), "n_distinct": int(group.nunique()),
                         "judgeable": bool((~ok).sum() <= JUDGEABLE * v.size)})
    return pd.DataFrame(rows, columns=list(CLAIM_COLUMNS))


def reach_rows(df: pd.DataFrame, claim_list: Iterable[Claim] = CLAIMS, confidence: float = 0.95) -> pd.DataFrame:
    """How often each pair of a pairwise claim reaches: "``subject`` reaches more often than ``other``".

    On each placement the paired difference ``reached(subject) - reached(other)`` (1, 0 or -1); its mean
    is the difference of the two reach rates, with a cluster-bootstrap interval over the placements'
    distinct outcomes (:func:`claims`). The paper reports every run reaching (a difference of 0).

    Returns
    -------
    DataFrame
        Columns ``world, claim, subject, other, n, subject_reached, other_reached, subject_only,
        other_only, difference, ci_low, ci_high``, a row per world and pair, in the order of ``claim_list``
        (five-way claims, which have no pair, are left out; a pair is listed once).
    """
    _check_columns(df, ("world", "seed", "method", "reached"))
    pairs = []
    for c in claim_list:
        if len(c.others) == 1 and {c.subject, c.others[0]} not in [set(p) for p in pairs]:
            pairs.append((c.subject, c.others[0]))
    rows = []
    for world, g in df.groupby("world", sort=False):
        reached = g.pivot(index="seed", columns="method", values="reached").astype(float).fillna(0).astype(bool)
        for s, o in pairs:
            missing = [m for m in (s, o) if m not in reached.columns]
            if missing:
                raise ValueError(f"reach comparison needs methods {missing}, absent from the table")
            d = reached[s].astype(int) - reached[o].astype(int)
            lo, hi = difference_interval(d.to_numpy(), _outcome_groups(g, [s, o]).reindex(d.index).to_numpy(),
                                          confidence)
            rows.append({"world": world, "claim": f"{s} reaches more often than {o}", "subject": s, "other": o,
                         "n": int(d.size), "subject_reached": int(reached[s].sum()), "other_reached": int(reached[o].sum()),
                         "subject_only": int((d > 0).sum()), "other_only": int((d < 0).sum()),
                         "difference": float(d.mean()), "ci_low": lo, "ci_high": hi})
    return pd.DataFrame(rows, columns=["world", "claim", "subject", "other", "n", "subject_reached", "other_reached",
                                       "subject_only", "other_only", "difference", "ci_low", "ci_high"])
