import numpy as np
import pandas as pd
import pytest

import fahp
from fahp.experiments import readings
from fahp.present import report

PAPER7 = report.paper_table("table7")
CANDIDATES = {"MF_1": {"RM_dist": fahp.RM_DIST}, "MF_2": {"RM_safety": fahp.RM_SAFETY}}


def test_readings_is_the_cartesian_product():
    r = readings.readings({"equal": ("table4", "both"), "diagonal": ("crisp",)}, {"inverse": ("chang", "printed")})
    assert r == [{"fuzzify": {"equal": e, "diagonal": "crisp"}, "extent": {"inverse": i}}
                 for e in ("table4", "both") for i in ("chang", "printed")]
    assert len(readings.readings()) == 3 * 2 * 2


def test_reading_errors_on_a_subset_against_table7():
    t = readings.reading_errors(CANDIDATES, PAPER7, {"equal": ("table4", "both"), "diagonal": ("crisp", "table4")},
                                {"inverse": ("chang",)})
    assert len(t) == 4
    by = t.set_index(["equal", "diagonal"])
    # The asymmetric table4 reading misses both matrices by 0.38 (notebook 02); reading B fits MF_2 to 0.045.
    assert by.loc[("table4", "crisp"), "max_abs_diff"] == pytest.approx(0.38, abs=1e-9)
    assert by.loc[("both", "table4"), "MF_2 max|diff|"] == pytest.approx(0.045, abs=5e-4)
    assert by.loc[("both", "table4"), "MF_1 max|diff|"] == pytest.approx(0.19, abs=5e-3)
    assert t.iloc[0][["equal", "diagonal"]].tolist() == ["both", "table4"]  # tie on 0.19 broken by MF_2
    assert t["max_abs_diff"].is_monotonic_increasing


def test_max_diff_recomputed_by_hand_for_one_reading():
    t = readings.reading_errors(CANDIDATES, PAPER7, {"equal": ("table4",), "diagonal": ("crisp",)}, {"inverse": ("chang",)})
    rows = PAPER7[PAPER7.matrix == "MF_2"]
    by_hand = max(np.abs(fahp.extent_weights(fahp.fuzzify(fahp.RM_SAFETY, d, equal="table4")) - rows.loc[rows.d == d, ["w1", "w2", "w3"]]
                         .to_numpy()[0]).max() for d in rows.d)
    assert t.loc[0, "MF_2 max|diff|"] == pytest.approx(by_hand)


def test_candidates_multiply():
    cands = {"MF_1": {"RM_dist": fahp.RM_DIST}, "MF_2": {"RM_safety": fahp.RM_SAFETY, "RM_dist": fahp.RM_DIST}}
    t = readings.reading_errors(cands, PAPER7)
    assert len(t) == 24 and set(t["MF_2"]) == {"RM_safety", "RM_dist"}
    best = t.sort_values("max_abs_diff", kind="stable").iloc[0]
    assert best["MF_2"] == "RM_safety" and best["max_abs_diff"] > 0.02


def test_undefined_reading_is_infinite():
    paper = pd.DataFrame({"d": [0.5, 3.5], "matrix": ["M", "M"], "w1": [0.5, 0.5], "w2": [0.5, 0.5]})
    t = readings.reading_errors({"M": {"A": [[1, 3], [1 / 3, 1]]}}, paper, {"equal": ("table4",)}, {"inverse": ("chang",)})
    assert np.isinf(t.loc[0, "max_abs_diff"])


@pytest.mark.parametrize("cands, message", [({"MF_9": {"x": fahp.RM_DIST}}, "'MF_9' is not in"),
                                            ({"MF_1": {}}, "no candidate")])
def test_bad_candidates_raise(cands, message):
    with pytest.raises(ValueError, match=message):
        readings.reading_errors(cands, PAPER7)


# --- Table 7's ceiling -------------------------------------------------------------------------------

from fahp.decision import ahp as _ahp  # noqa: E402
from fahp.decision import fuzzy  # noqa: E402


@pytest.mark.parametrize("normalisation", readings.NORMALISATIONS)
def test_mf1_extents_are_disjoint_at_d_0_8_under_every_normalisation(normalisation):
    # The paper gives rotation 0.11 at d = 0.8; every possibility-based weighting gives it 0 there.
    s = readings.normalised_extents(fuzzy.fuzzify(_ahp.RM_DIST, 0.8), normalisation)
    assert np.all(np.diff(s, axis=1) >= 0)  # sorted l <= m <= u
    assert s[0, 0] > s[1, 2]  # l_distance > u_rotation
    gap = readings.overlap_gaps(_ahp.RM_DIST, 0.8, normalisation)
    assert gap[0] == 0 and gap[1] > 0.19 and gap[2] > 0
    w = readings._ceiling_weights(fuzzy.fuzzify(_ahp.RM_DIST, 0.8), normalisation, "possibility")
    assert w[1] == 0.0


def test_chang_extents_hand_computed_at_d_0_8():
    # Chang's l_1 = 0.50 > u_2 = 0.31 (the figures); the gap is their difference.
    s = readings.normalised_extents(fuzzy.fuzzify(_ahp.RM_DIST, 0.8), "chang")
    np.testing.assert_allclose(s, fuzzy.synthetic_extents(fuzzy.fuzzify(_ahp.RM_DIST, 0.8)), rtol=0, atol=1e-15)
    assert round(s[0, 0], 2) == 0.50 and round(s[1, 2], 2) == 0.31


def test_wang_elhag_normalisation_by_hand():
    mf = fuzzy.fuzzify(_ahp.RM_DIST, 0.5)
    rows = mf.sum(axis=1)
    s = readings.normalised_extents(mf, "wang-elhag")
    l, m, u = rows.T
    assert s[1, 0] == pytest.approx(l[1] / (l[1] + u[0] + u[2]))
    assert s[1, 1] == pytest.approx(m[1] / m.sum())
    assert s[1, 2] == pytest.approx(u[1] / (u[1] + l[0] + l[2]))


def test_onsets_and_their_ratio():
    # Chang's: rotation overlaps from d = 1.31 (weight from 1.4 on the paper's grid), safety from 1.60.
    assert readings.overlap_onset(_ahp.RM_DIST, 1, "chang") == 1.31
    assert readings.overlap_onset(_ahp.RM_DIST, 2, "chang") == 1.6
    assert np.isnan(readings.overlap_onset(_ahp.RM_DIST, 1, "crisp"))
    p = readings.paper_onsets(PAPER7, "MF_1")
    assert p[1] == (0.7, 0.8) and p[2] == (1.1, 1.2)
    # the paper's ratio lies in (1.1 / 0.8, 1.2 / 0.7); Chang's does not, whatever the scale of d
    assert 1.6 / 1.31 < 1.1 / 0.8
    curve = readings.gap_curve(_ahp.RM_DIST, 1, "chang", [0.8, 1.31, 5.0])
    assert curve[0] > 0 > curve[1] and np.isnan(curve[2])


def test_mf2_equals_the_mf1_means_for_d_1_3_to_1_5_only():
    t = readings.mf2_from_mf1(PAPER7)
    agree = t[("agree", "")]
    assert agree.loc[[1.3, 1.4, 1.5]].all() and not agree.loc[[0.8, 0.9, 1.0, 1.1, 1.2]].any()


def test_ceiling_search_size_and_best():
    t = readings.ceiling_search({"MF_1": _ahp.RM_DIST, "MF_2": _ahp.RM_SAFETY}, PAPER7)
    assert len(t) == 6 * 4 * 2 + 6 and (np.diff(t.max_abs_diff) >= 0).all()
    assert t.max_abs_diff.min() == pytest.approx(0.19, abs=0.005)  # reading B, as the narrower search
    assert (t["MF_1 max|diff|"] > 0.1).all()  # no reading comes near the printed MF_1


def test_bad_normalisation_raises():
    with pytest.raises(ValueError, match="normalisation must be one of"):
        readings.normalised_extents(fuzzy.fuzzify(_ahp.RM_DIST, 0.5), "geometric")
