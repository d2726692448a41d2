import numpy as np
import pandas as pd
import pytest
from hypothesis import given
from hypothesis import strategies as st

import fahp
from fahp import paths
from tests.strategies import reciprocal_matrices

D_VALUES = np.round(np.arange(0.5, 1.51, 0.1), 1)


# --- fuzzification (Table 4, Eq. 19) ------------------------------------------------

def test_mf1_matches_the_papers_printed_matrix(rm1):
    printed = pd.read_csv(paths.PAPER / "mf1_d05.csv")
    mf = fahp.fuzzify(rm1, 0.5)
    for r in printed.itertuples():
        np.testing.assert_allclose(mf[r.row - 1, r.col - 1].round(2), [r.l, r.m, r.u], atol=1e-9)
    # The row the paper's typesetting lost, from Eq. 19 by hand.
    np.testing.assert_allclose(mf[0, 1], [3.5, 4, 4.5])
    np.testing.assert_allclose(mf[0, 2], [5.5, 6, 6.5])


def test_edge_rules_of_table4():
    np.testing.assert_allclose(fahp.tfn(1, 0.7), [1, 1, 1.7])
    np.testing.assert_allclose(fahp.tfn(9, 0.7), [8.3, 9, 9])
    np.testing.assert_allclose(fahp.tfn(4, 0.7), [3.3, 4, 4.7])


def test_equal_importance_readings(rm_safety):
    mf = fahp.fuzzify(rm_safety, 1.0)  # the model's symmetric reading: (1, 1, 1 + d) on both sides
    np.testing.assert_allclose(mf[0, 1], [1, 1, 2])
    np.testing.assert_allclose(mf[1, 0], [1, 1, 2])
    np.testing.assert_allclose(mf[2, 0], [3, 4, 5])
    w = fahp.extent_weights(mf)
    assert w[0] == w[1]  # distance and rotation, "the same priority" in RM_safety, weigh the same
    asym = fahp.fuzzify(rm_safety, 1.0, equal="table4")
    np.testing.assert_allclose(asym[0, 1], [1, 1, 2])
    np.testing.assert_allclose(asym[1, 0], [0.5, 1, 1])
    w = fahp.extent_weights(fahp.fuzzify(rm_safety, 1.5, equal="table4"))
    assert w[0] > w[1]  # the asymmetric reading favours whichever objective is listed first
    np.testing.assert_allclose(mf[0, 2], [0.2, 0.25, 1 / 3])
    crisp = fahp.fuzzify(rm_safety, 1.0, equal="crisp")
    np.testing.assert_allclose(crisp[0, 1], [1, 1, 1])
    np.testing.assert_allclose(crisp[1, 0], [1, 1, 1])


def test_rounded_reciprocals_are_snapped_to_saaty_integers():
    mf = fahp.fuzzify([[1, 4, 6], [0.25, 1, 2], [0.1667, 0.5, 1]], 0.5)
    np.testing.assert_allclose(mf[0, 2], [5.5, 6, 6.5])


@given(reciprocal_matrices(), st.floats(0.05, 0.95))
def test_fuzzified_matrix_is_reciprocal_and_ordered(a, d):
    mf = fahp.fuzzify(a, d, equal="table4")  # the reciprocal reading; "both" is reciprocal off the 1s only
    assert np.all(mf[..., 0] <= mf[..., 1]) and np.all(mf[..., 1] <= mf[..., 2])
    np.testing.assert_allclose(mf[..., 1], a, rtol=1e-12)
    np.testing.assert_allclose(mf.transpose(1, 0, 2), 1 / mf[..., ::-1], rtol=1e-12)


# --- extent analysis (Eqs. 20-28) ---------------------------------------------------

def test_possibility_cases():
    assert fahp.possibility((1, 3, 5), (1, 2, 3)) == 1.0  # m2 >= m1
    assert fahp.possibility((1, 2, 3), (3, 4, 5)) == 0.0  # l1 >= u2
    # Falling side of M2 = (1,2,4) meets rising side of M1 = (2,3,4): (4-x)/2 = x-2 -> x = 8/3, h = 2/3.
    assert fahp.possibility((1, 2, 4), (2, 3, 4)) == pytest.approx(2 / 3)
    assert fahp.intersection((1, 2, 4), (2, 3, 4)) == pytest.approx((8 / 3, 2 / 3))
    assert fahp.tfn_membership(8 / 3, (1, 2, 4)) == pytest.approx(2 / 3)
    assert fahp.tfn_membership(8 / 3, (2, 3, 4)) == pytest.approx(2 / 3)


def test_synthetic_extent_hand_computed(rm1):
    mf = fahp.fuzzify(rm1, 0.5)
    rows = mf.sum(axis=1)
    total = rows.sum(axis=0)
    s = fahp.synthetic_extents(mf)
    np.testing.assert_allclose(s[0], [rows[0, 0] / total[2], rows[0, 1] / total[1], rows[0, 2] / total[0]])
    printed = fahp.synthetic_extents(mf, inverse="printed")
    np.testing.assert_allclose(printed, rows / total)


def test_textbook_extent_analysis_gives_zero_weights_at_d_08(rm1):
    # A known fact: the textbook reading gives (1, 0, 0) at d = 0.8.
    np.testing.assert_allclose(fahp.extent_weights(fahp.fuzzify(rm1, 0.8)), [1, 0, 0])


def test_extent_weights_hand_computed_at_d_15(rm1):
    mf = fahp.fuzzify(rm1, 1.5)
    s = fahp.synthetic_extents(mf)
    v21 = fahp.possibility(s[1], s[0])
    v31 = fahp.possibility(s[2], s[0])
    assert 0 < v21 < 1 and v31 == 0
    dprime = np.array([1.0, min(v21, fahp.possibility(s[1], s[2])), min(v31, fahp.possibility(s[2], s[1]))])
    np.testing.assert_allclose(fahp.extent_weights(mf), dprime / dprime.sum())


@given(reciprocal_matrices(), st.floats(0.05, 0.95), st.sampled_from(["chang", "printed"]))
def test_extent_weights_in_unit_interval_and_sum_to_one(a, d, inverse):
    w = fahp.extent_weights(fahp.fuzzify(a, d), inverse=inverse)
    assert np.all((w >= 0) & (w <= 1))
    assert w.sum() == pytest.approx(1.0)


@given(reciprocal_matrices(n_min=3), st.floats(0.05, 0.95), st.randoms())
def test_permuting_criteria_permutes_fuzzy_weights(a, d, rnd):
    p = list(range(a.shape[0]))
    rnd.shuffle(p)
    mf = fahp.fuzzify(a, d)
    mfp = mf[np.ix_(p, p)]
    np.testing.assert_allclose(fahp.extent_weights(mfp), fahp.extent_weights(mf)[p], atol=1e-12)
    np.testing.assert_allclose(fahp.buckley_weights(mfp), fahp.buckley_weights(mf)[p], atol=1e-12)


# --- Buckley ---------------------------------------------------------------------------

def test_buckley_on_crisp_matrix_is_the_geometric_mean(rm1):
    crisp = np.repeat(rm1[..., None], 3, axis=2)
    g = np.prod(rm1, axis=1) ** (1 / 3)
    np.testing.assert_allclose(fahp.buckley_weights(crisp), g / g.sum())


@given(reciprocal_matrices(), st.floats(0.05, 0.95))
def test_buckley_weights_are_positive(a, d):
    w = fahp.buckley_weights(fahp.fuzzify(a, d))
    assert np.all(w > 0) and w.sum() == pytest.approx(1.0)


# --- bad input -----------------------------------------------------------------------------

@pytest.mark.parametrize("d, message", [(0, "d must be > 0"), (-0.5, "d must be > 0"), (np.nan, "d must be a finite number, got nan"),
                                        (2.0, "lower bound of judgement 2"), (2.5, "lower bound of judgement 2")])
def test_bad_d_raises(rm1, d, message):
    with pytest.raises(ValueError, match=message):
        fahp.fuzzify(rm1, d)


def test_bad_crisp_matrix_raises_through_fuzzify():
    with pytest.raises(ValueError, match="not reciprocal"):
        fahp.fuzzify([[1, 4], [1, 1]], 0.5)
    with pytest.raises(ValueError, match="outside Saaty's 1-9 scale"):
        fahp.fuzzify([[1, 12], [1 / 12, 1]], 0.5)
    with pytest.raises(ValueError, match="equal must be"):
        fahp.fuzzify([[1, 2], [0.5, 1]], 0.5, equal="wide")


@pytest.mark.parametrize(
    "mf, message",
    [
        (np.ones((0, 0, 3)), "empty"),
        (np.ones((3, 3)), r"shape \(n, n, 3\)"),
        (np.ones((3, 2, 3)), r"shape \(n, n, 3\)"),
        (np.ones((2, 2, 4)), r"shape \(n, n, 3\)"),
        (np.array([[[1, 1, 1], [2, 1, 3]], [[0.3, 1, 0.5], [1, 1, 1]]]), "l > m"),
        (np.array([[[1, 1, 1], [1, 3, 2]], [[0.3, 0.5, 1], [1, 1, 1]]]), "m > u"),
        (np.array([[[1, 1, 1], [0, 1, 2]], [[0.5, 1, 1], [1, 1, 1]]]), "positive"),
        (np.full((2, 2, 3), np.nan), "NaN"),
    ],
)
def test_bad_fuzzy_matrix_raises(mf, message):
    for f in (fahp.extent_weights, fahp.buckley_weights, fahp.synthetic_extents):
        with pytest.raises(ValueError, match=message):
            f(mf)


@pytest.mark.parametrize("m2, m1, message", [((1, 2), (1, 2, 3), "shape"), ((3, 2, 1), (1, 2, 3), "l <= m <= u"),
                                             ((1, 2, 3), (1, np.inf, 3), "NaN")])
def test_bad_fuzzy_numbers_raise(m2, m1, message):
    with pytest.raises(ValueError, match=message):
        fahp.possibility(m2, m1)


def test_bad_options_raise(rm1):
    mf = fahp.fuzzify(rm1, 0.5)
    with pytest.raises(ValueError, match="inverse must be"):
        fahp.extent_weights(mf, inverse="other")
    with pytest.raises(ValueError, match="method must be"):
        fahp.objective_weights(rm1, "other", 0.5)
