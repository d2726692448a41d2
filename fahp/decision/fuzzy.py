"""Fuzzy AHP: triangular fuzzy judgements and two prioritisations (Section 4).

Fuzzification of a crisp judgement matrix with Table 4 and Eq. 19
(:func:`fuzzify`), Chang's (1996) extent analysis (Eqs. 20-28,
:func:`extent_weights`) and, beside it, Buckley's (1985) geometric-mean fuzzy
AHP (:func:`buckley_weights`). A triangular fuzzy number (TFN) is a length-3
array ``(l, m, u)`` with ``0 < l <= m <= u``; a fuzzy judgement matrix has
shape ``(n, n, 3)``. The readings of the paper that matter are options:
``equal`` (the fuzzy number of an off-diagonal equal-importance judgement),
``diagonal`` and ``inverse`` (Eq. 22's inverse of the grand total); the
model's choices are :mod:`fahp.model`'s, and docs/reconstructions.md and
notebook 02 compare them with the paper's Table 7. :func:`objective_weights`
is the one dispatcher of every method; :func:`d_rule` fixes the model's d.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    import pandas as pd

from .. import model
from .. import validate as checks
from .ahp import RECIPROCAL_RTOL, RM_DIST, RM_SAFETY, ahp_weights, check_judgement_matrix

__all__ = [
    "tfn",
    "tfn_membership",
    "check_fuzzy_matrix",
    "fuzzify",
    "synthetic_extents",
    "possibility",
    "intersection",
    "extent_weights",
    "possibility_weights",
    "buckley_weights",
    "OBJECTIVE_METHODS",
    "objective_weights",
    "priority_table",
    "d_rule",
]

_EQUAL = ("table4", "both", "crisp")
_DIAGONAL = ("crisp", "table4")
_INVERSE = ("chang", "printed")


def tfn(a: float, d: float) -> np.ndarray:
    """Triangular fuzzy number of one crisp judgement ``a >= 1`` (Table 4).

    ``1 -> (1, 1, 1 + d)``, ``9 -> (9 - d, 9, 9)``, otherwise
    ``(a - d, a, a + d)``; Table 4's fuzzy scale stays inside Saaty's 1–9.

    Parameters
    ----------
    a : float
        Crisp judgement on Saaty's scale, ``1 <= a <= 9``.
    d : float
        Fuzzification factor, ``d > 0``.

    Returns
    -------
    ndarray, shape (3,)

    Raises
    ------
    ValueError
        If ``a`` is outside [1, 9], ``d <= 0``, or ``a - d <= 0``.
    """
    _check_d(d)
    a = checks.finite(a, "judgement")
    if not 1.0 - 1e-9 <= a <= 9.0 + 1e-9:
        raise ValueError(f"judgement {a:g} is outside Saaty's 1-9 scale")
    if np.isclose(a, 1.0):
        return np.array([1.0, 1.0, 1.0 + d])
    if np.isclose(a, 9.0):
        return np.array([9.0 - d, 9.0, 9.0])
    if a - d <= 0:
        raise ValueError(
            f"d = {d:g} makes the lower bound of judgement {a:g} non-positive ({a - d:g})"
        )
    return np.array([a - d, a, a + d])


def _check_d(d: float) -> None:
    d = checks.positive(d, "fuzzification factor d")
    if d >= 9:
        raise ValueError(f"fuzzification factor d must be < 9 (Table 4's (9 - d, 9, 9) needs 9 - d > 0), got {d:g}")


def _check_reciprocal(a: np.ndarray) -> None:
    """Raise unless the modal values are reciprocal and the diagonal is (1, 1, u) (every reading's is)."""
    n = a.shape[0]
    diag = a[np.arange(n), np.arange(n)]
    bad = np.flatnonzero(~(np.isclose(diag[:, 0], 1.0) & np.isclose(diag[:, 1], 1.0)))
    if bad.size:
        i = int(bad[0])
        raise ValueError(f"fuzzy judgement matrix diagonal must be (1, 1, u), got {_tfn_text(a[i, i])} at ({i}, {i})")
    prod = a[..., 1] * a[..., 1].T
    bad = np.argwhere(np.abs(prod - 1.0) > RECIPROCAL_RTOL)
    if bad.size:
        i, j = (int(v) for v in bad[0])
        raise ValueError(
            f"fuzzy judgement matrix is not reciprocal: m[{i},{j}] * m[{j},{i}] = {prod[i, j]:.4g}, expected 1"
        )


def tfn_membership(x, m) -> np.ndarray:
    """Membership function of a triangular fuzzy number (Eq. 18).

    Parameters
    ----------
    x : array_like
        Points at which to evaluate.
    m : array_like, shape (3,)
        The TFN ``(l, m, u)``.

    Returns
    -------
    ndarray
        ``mu_M(x)`` in [0, 1], same shape as ``x``. A degenerate side
        (``l == m`` or ``m == u``) is a vertical edge.
    """
    l, mid, u = _check_tfn(m, "fuzzy number")
    x = np.asarray(x, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        rise = np.where(mid > l, (x - l) / (mid - l), 1.0)
        fall = np.where(u > mid, (u - x) / (u - mid), 1.0)
    mu = np.where(x <= mid, rise, fall)
    return np.where((x < l) | (x > u), 0.0, np.clip(mu, 0.0, 1.0))


def _tfn_text(t) -> str:
    return "(" + ", ".join(f"{float(x):.4g}" for x in t) + ")"


def _check_tfn(m, name: str) -> np.ndarray:
    t = checks.array(m, name)
    if t.shape != (3,):
        raise ValueError(f"{name} must be a triangular fuzzy number (l, m, u), got shape {t.shape}")
    if not (t[0] <= t[1] <= t[2]):
        raise ValueError(f"{name} must satisfy l <= m <= u, got {_tfn_text(t)}")
    return t


def check_fuzzy_matrix(mf) -> np.ndarray:
    """Validate a fuzzy judgement matrix of shape ``(n, n, 3)``.

    Raises
    ------
    ValueError
        If it is empty, of the wrong shape, non-finite, non-positive, or has
        an entry with ``l > m`` or ``m > u``.
    """
    a = checks.array(mf, "fuzzy judgement matrix")
    if a.ndim != 3 or a.shape[0] != a.shape[1] or a.shape[2] != 3:
        raise ValueError(f"fuzzy judgement matrix must have shape (n, n, 3), got {a.shape}")
    if np.any(a <= 0):
        i, j, _ = np.argwhere(a <= 0)[0]
        raise ValueError(f"fuzzy judgement matrix entries must be positive, got {_tfn_text(a[i, j])} at ({i}, {j})")
    for name, bad in (("l > m", a[..., 0] > a[..., 1]), ("m > u", a[..., 1] > a[..., 2])):
        if np.any(bad):
            i, j = np.argwhere(bad)[0]
            raise ValueError(
                f"fuzzy judgement matrix entry ({i}, {j}) = {_tfn_text(a[i, j])} has {name}"
            )
    return a


def _snap(a: float, rtol: float) -> float:
    # Judgements typed as rounded reciprocals (0.1667 -> 5.9988) are meant to
    # be Saaty integers; fuzzify the integer so MF matches Table 4 exactly.
    r = round(a)
    return float(r) if r >= 1 and abs(a - r) <= rtol * a else float(a)


def fuzzify(rm, d: float, equal: str = model.EQUAL, diagonal: str = model.DIAGONAL,
            rtol: float = RECIPROCAL_RTOL, *, validate: bool = True) -> np.ndarray:
    """Fuzzify a crisp reciprocal judgement matrix (Table 4, Eq. 19).

    For each pair ``i != j`` the judgement that is ``>= 1`` gets its Table 4
    fuzzy number and its mirror entry the reciprocal
    ``(l, m, u)^-1 = (1/u, 1/m, 1/l)``; the diagonal is ``(1, 1, 1)``.

    Parameters
    ----------
    rm : array_like, shape (n, n)
        Crisp reciprocal judgement matrix on Saaty's 1–9 scale.
    d : float
        Fuzzification factor, ``d > 0`` and smaller than every judgement
        ``a > 1`` in the matrix.
    equal : {"table4", "both", "crisp"}, optional
        Fuzzy number of an off-diagonal equal-importance judgement (see the
        module docstring).
    diagonal : {"crisp", "table4"}, optional
        Fuzzy number of the diagonal (see the module docstring).
    rtol : float, optional
        Reciprocity tolerance; also the tolerance for snapping a judgement to
        the nearest Saaty integer.
    validate : bool, optional
        Check ``rm`` (default); False for a matrix that
        :func:`fahp.decision.ahp.check_judgement_matrix` has already returned.

    Returns
    -------
    ndarray, shape (n, n, 3)

    Raises
    ------
    ValueError
        For an invalid crisp matrix, ``d <= 0``, a ``d`` that makes a lower
        bound ``<= 0``, a judgement outside 1/9..9, or an unknown ``equal``.

    Examples
    --------
    >>> fuzzify([[1, 4, 6], [1/4, 1, 2], [1/6, 1/2, 1]], 0.5)[1].round(2)
    array([[0.22, 0.25, 0.29],
           [1.  , 1.  , 1.  ],
           [1.5 , 2.  , 2.5 ]])
    """
    if equal not in _EQUAL:
        raise ValueError(f"equal must be one of {_EQUAL}, got {equal!r}")
    if diagonal not in _DIAGONAL:
        raise ValueError(f"diagonal must be one of {_DIAGONAL}, got {diagonal!r}")
    a = check_judgement_matrix(rm, rtol) if validate else rm
    _check_d(d)
    n = a.shape[0]
    mf = np.ones((n, n, 3))
    if diagonal == "table4":
        mf[np.arange(n), np.arange(n)] = tfn(1.0, d)
    for i in range(n):
        for j in range(i + 1, n):
            # The dominant side of the pair carries Table 4's number.
            hi, lo = ((i, j), (j, i)) if a[i, j] >= a[j, i] else ((j, i), (i, j))
            value = _snap(a[hi], rtol)
            if value == 1.0:
                hi, lo = (i, j), (j, i)  # equal importance: Table 4's number above the diagonal
                if equal == "crisp":
                    continue
            t = tfn(value, d)
            mf[hi] = t
            mf[lo] = t if (value == 1.0 and equal == "both") else 1.0 / t[::-1]
    return mf


def synthetic_extents(mf, inverse: str = model.INVERSE) -> np.ndarray:
    """Fuzzy synthetic extent of every criterion (Eqs. 20–22).

    ``S_i = (sum_j M_ij) ⊙ (sum_i sum_j M_ij)^-1`` with the component-wise
    product of Eq. 21.

    Parameters
    ----------
    mf : array_like, shape (n, n, 3)
        Fuzzy judgement matrix.
    inverse : {"chang", "printed"}, optional
        ``"chang"``: the fuzzy inverse ``(1/u, 1/m, 1/l)`` of the grand total
        (Chang 1996; keeps ``l <= m <= u``). ``"printed"``: Eq. 22 as printed,
        ``(1/l, 1/m, 1/u)``.

    Returns
    -------
    ndarray, shape (n, 3)
        ``S_i = (l_i, m_i, u_i)``; with ``"printed"`` the components need not
        be ordered.
    """
    if inverse not in _INVERSE:
        raise ValueError(f"inverse must be one of {_INVERSE}, got {inverse!r}")
    a = check_fuzzy_matrix(mf)
    rows = a.sum(axis=1)
    total = rows.sum(axis=0)
    inv = 1.0 / total[::-1] if inverse == "chang" else 1.0 / total
    return rows * inv


def possibility(m2, m1) -> float:
    """Degree of possibility ``V(M2 >= M1)`` of two TFNs (Eqs. 23–24).

    ``1`` if ``m2 >= m1``; ``0`` if ``l1 >= u2``; otherwise the height of the
    intersection of M2's falling and M1's rising side,
    ``(l1 - u2) / ((m2 - u2) - (m1 - l1))`` (Figure 5).

    Parameters
    ----------
    m2, m1 : array_like, shape (3,)
        TFNs ``(l, m, u)``.

    Returns
    -------
    float in [0, 1]

    Raises
    ------
    ValueError
        If either argument is not a valid TFN.

    Examples
    --------
    >>> possibility((1, 2, 4), (2, 3, 4))
    0.6666666666666666
    """
    l2, mid2, u2 = _check_tfn(m2, "M2")
    l1, mid1, u1 = _check_tfn(m1, "M1")
    if mid2 >= mid1:
        return 1.0
    if l1 >= u2:
        return 0.0
    return float((l1 - u2) / ((mid2 - u2) - (mid1 - l1)))


def intersection(m2, m1) -> tuple[float, float]:
    """The point ``(x, height)`` where M2's falling side meets M1's rising side (Figure 5).

    ``height`` is ``possibility(m2, m1)`` when ``m2 < m1`` and the two overlap.

    Raises
    ------
    ValueError
        If the sides do not cross (``m2 >= m1`` or ``l1 >= u2``).
    """
    l2, mid2, u2 = _check_tfn(m2, "M2")
    l1, mid1, u1 = _check_tfn(m1, "M1")
    if mid2 >= mid1 or l1 >= u2:
        raise ValueError("M2's falling side does not cross M1's rising side")
    h = possibility(m2, m1)
    return float(l1 + h * (mid1 - l1)), h


def _pairwise_possibility(s: np.ndarray) -> np.ndarray:
    """``V[i, k] = V(S_i >= S_k)`` for all pairs, vectorised Eq. 24."""
    m, u = s[:, 1][:, None], s[:, 2][:, None]
    lk, mk = s[:, 0][None, :], s[:, 1][None, :]
    with np.errstate(divide="ignore", invalid="ignore"):
        mid = (lk - u) / ((m - u) - (mk - lk))
    return np.where(m >= mk, 1.0, np.where(lk >= u, 0.0, mid))


def extent_weights(mf, inverse: str = model.INVERSE) -> np.ndarray:
    """Criterion weights by Chang's extent analysis (Eqs. 20–28).

    ``d'(A_i) = min_{k != i} V(S_i >= S_k)`` (Eqs. 25–26), the vector ``W'``
    (Eq. 27) normalised to sum to 1 (Eq. 28).

    Parameters
    ----------
    mf : array_like, shape (n, n, 3)
        Fuzzy judgement matrix (e.g. from :func:`fuzzify`).
    inverse : {"chang", "printed"}, optional
        Reading of Eq. 22, see :func:`synthetic_extents`.

    Returns
    -------
    ndarray, shape (n,)
        Weights in [0, 1] summing to 1. Zeros are common: a criterion whose
        extent does not overlap the best one gets weight 0 (the known
        weakness discussed by Wang, Luo & Hua, 2008).

    Raises
    ------
    ValueError
        For an invalid fuzzy matrix.
    """
    _check_reciprocal(check_fuzzy_matrix(mf))
    s = synthetic_extents(mf, inverse)
    n = s.shape[0]
    if n == 1:
        return np.ones(1)
    if inverse == "printed":
        # Eq. 22 as printed can reorder l, m, u; Eq. 24 assumes a TFN, so sort.
        s = np.sort(s, axis=1)
    return possibility_weights(s)


def possibility_weights(s) -> np.ndarray:
    """Eqs. 25-28 on extents ``s`` (n >= 2, each row an ordered ``(l, m, u)``): ``d'(A_i) =
    min_{k != i} V(S_i >= S_k)``, normalised to sum to 1."""
    v = _pairwise_possibility(np.asarray(s, dtype=float))
    np.fill_diagonal(v, np.inf)
    dprime = v.min(axis=1)
    # The extent with the largest m has V = 1 against all others, so the sum is >= 1.
    return dprime / dprime.sum()


def buckley_weights(mf) -> np.ndarray:
    """Criterion weights by Buckley's (1985) geometric-mean fuzzy AHP.

    ``r_i = (prod_j M_ij)^(1/n)`` component-wise, fuzzy weights
    ``w_i = r_i ⊙ (sum_k r_k)^-1`` with the fuzzy inverse, defuzzified by the
    centroid ``(l + m + u) / 3`` and normalised. Unlike extent analysis it
    never gives a criterion zero weight.

    Parameters
    ----------
    mf : array_like, shape (n, n, 3)
        Fuzzy judgement matrix.

    Returns
    -------
    ndarray, shape (n,)
        Positive weights summing to 1.
    """
    a = check_fuzzy_matrix(mf)
    n = a.shape[0]
    r = np.exp(np.log(a).mean(axis=1))  # geometric mean over j, shape (n, 3)
    fuzzy_w = r / r.sum(axis=0)[::-1]
    crisp = fuzzy_w.mean(axis=1)
    return crisp / crisp.sum() if n > 1 else np.ones(1)


#: Where objective weights come from: crisp AHP (Eqs. 2–3), the paper's fuzzy
#: AHP by extent analysis (Eqs. 19–28), or Buckley's geometric mean.
OBJECTIVE_METHODS = ("ahp", "fahp", "buckley")


def objective_weights(rm, method: str, d: float | None = None, *, equal: str = model.EQUAL,
                      inverse: str = model.INVERSE, diagonal: str = model.DIAGONAL, validate: bool = True) -> np.ndarray:
    """Objective weights ``W_obj`` of a judgement matrix by any method: the one dispatcher.

    Parameters
    ----------
    rm : array_like, shape (n, n)
        Crisp reciprocal judgement matrix.
    method : {"ahp", "fahp", "buckley"}
        See :data:`OBJECTIVE_METHODS`.
    d : float, optional
        Fuzzification factor; required by the fuzzy methods, refused by ``"ahp"``.
    equal, inverse, diagonal : str, optional
        Fuzzy readings, see :func:`fuzzify` and :func:`synthetic_extents`
        (``inverse`` is used by ``"fahp"`` only); checked for every method.
    validate : bool, optional
        Check ``rm`` (default); False for a matrix that
        :func:`fahp.decision.ahp.check_judgement_matrix` has already returned.

    Returns
    -------
    ndarray, shape (n,)
        Non-negative weights summing to 1.

    Raises
    ------
    ValueError
        For an unknown method or reading, ``d`` given to ``"ahp"`` or missing
        for a fuzzy method, or an invalid matrix or ``d``.

    Examples
    --------
    >>> objective_weights([[1, 4, 6], [1/4, 1, 2], [1/6, 1/2, 1]], "fahp", 1.5).round(4)
    array([0.8766, 0.1234, 0.    ])
    """
    if method not in OBJECTIVE_METHODS:
        raise ValueError(f"method must be one of {OBJECTIVE_METHODS}, got {method!r}")
    for name, value, allowed in (("equal", equal, _EQUAL), ("diagonal", diagonal, _DIAGONAL),
                                 ("inverse", inverse, _INVERSE)):
        if value not in allowed:
            raise ValueError(f"{name} must be one of {allowed}, got {value!r}")
    if method == "ahp":
        if d is not None:
            raise ValueError(f"the fuzzification factor d applies to the fuzzy methods only, got d = {d} "
                             "with method 'ahp'")
        return ahp_weights(rm, validate=validate)
    if d is None:
        raise ValueError(f"method {method!r} needs a fuzzification factor d > 0")
    mf = fuzzify(rm, d, equal=equal, diagonal=diagonal, validate=validate)
    return extent_weights(mf, inverse=inverse) if method == "fahp" else buckley_weights(mf)


def priority_table(matrices: dict, ds, method: str = "fahp", **reading) -> "pd.DataFrame":
    """Fuzzy priority vectors of several matrices over a sweep of ``d`` (Table 7).

    Parameters
    ----------
    matrices : dict
        ``{name: crisp judgement matrix}``, e.g. ``{"MF_1": RM_1, "MF_2": RM_safety}``.
    ds : iterable of float
        Fuzzification factors.
    method : {"fahp", "buckley"}
        Extent analysis (the paper's) or Buckley's geometric mean (:func:`objective_weights`).
    **reading
        Passed to :func:`objective_weights` (``equal``, ``diagonal``, ``inverse``).

    Returns
    -------
    DataFrame
        Columns ``d, matrix, w1, w2, ..., wn``.
    """
    import pandas as pd

    rows = []
    for name, rm in matrices.items():
        for d in ds:
            w = objective_weights(rm, method, float(d), **reading)
            rows.append({"d": round(float(d), 2), "matrix": name, **{f"w{i + 1}": x for i, x in enumerate(w)}})
    return pd.DataFrame(rows)


def d_rule(grid=model.D_GRID, matrices=None, equal: str = model.EQUAL, min_objectives: int = 2) -> float:
    """The smallest d of ``grid`` at which extent analysis keeps ``min_objectives`` objectives in every matrix.

    Chang's extent analysis gives a weight of exactly 0 to an objective whose
    synthetic extent does not overlap the best one; at small d the paper's
    matrices collapse to a single objective (RM_dist to (1, 0, 0), RM_safety
    to (0, 0, 1)), which is no longer a multi-objective decision. The rule
    takes the first d of the paper's own sweep at which each of the paper's
    matrices (default RM_dist and RM_safety) weighs at least two objectives;
    it gives :data:`fahp.model.D`.

    >>> d_rule()
    1.4
    """
    matrices = (RM_DIST, RM_SAFETY) if matrices is None else matrices
    for d in grid:
        if all((objective_weights(rm, "fahp", d, equal=equal) > 0).sum() >= min_objectives
               for rm in matrices):
            return float(d)
    raise ValueError(f"no d in {tuple(grid)} keeps {min_objectives} objectives in every matrix")
