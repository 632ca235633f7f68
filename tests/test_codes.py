"""Design-code dynamic allowances and P(DAF > 1 + allowance) of a Monte Carlo result.

Each allowance is compared with a published worked example where one was found (the
values rounded as published) and with the code's formula evaluated here, independently,
at several points including the band edges.
"""

import math

import numpy as np
import pytest
from scipy import stats

from bvi_nb import codes
from bvi_nb.codes import dynamic_allowance, exceedance, joint_factor
from bvi_nb.fitting import DoubleLogNormal
from bvi_nb.montecarlo.result import MonteCarloResult

FT = 0.3048  # m per international foot


# --------------------------------------------------------------------- AASHTO LRFD


def test_aashto_lrfd_table_3_6_2_1_1():
    assert dynamic_allowance("aashto-lrfd") == 0.33
    assert dynamic_allowance("aashto-lrfd", limit_state="strength") == 0.33
    assert dynamic_allowance("aashto-lrfd", limit_state="fatigue") == 0.15
    assert dynamic_allowance("aashto-lrfd", limit_state="deck-joints") == 0.75
    # arguments the code does not use are checked, then ignored
    assert dynamic_allowance("AASHTO-LRFD", span=30.0, frequency=3.0, n_axles=3) == 0.33


def test_aashto_lrfd_refuses_an_unknown_limit_state():
    with pytest.raises(ValueError, match="limit_state"):
        dynamic_allowance("aashto-lrfd", limit_state="service")
    with pytest.raises(ValueError, match="limit_state"):
        dynamic_allowance("aashto-lrfd", limit_state=None)


# --------------------------------------------------------------------- AASHTO Standard


def _impact_standard(span_m):
    """3.8.2.1, Eq. (3-1), written out here: I = 50 / (L + 125), L in ft, at most 0.30."""
    return min(50.0 / (span_m / FT + 125.0), 0.30)


def test_aashto_standard_matches_published_examples():
    # BT-72 girder worked example (AASHTO Standard, STD Eq. 3-1): L = 36.6 m -> I = 0.204
    assert dynamic_allowance("aashto-standard", span=36.6) == pytest.approx(0.204, abs=5e-4)
    # L = 30 m = 98.4 ft -> I = 50 / 223.4 = 0.2238
    assert dynamic_allowance("aashto-standard", span=30.0) == pytest.approx(0.2238, abs=5e-5)


@pytest.mark.parametrize("span", [1.0, 12.0, 12.8, 20.0, 50.0, 100.0, 300.0])
def test_aashto_standard_formula(span):
    assert dynamic_allowance("aashto-standard", span=span) == pytest.approx(
        _impact_standard(span), rel=1e-14)


def test_aashto_standard_cap_governs_below_41_7_ft():
    edge = (50.0 / 0.30 - 125.0) * FT  # 41.667 ft = 12.70 m
    assert edge == pytest.approx(12.700, abs=1e-3)
    for span in (0.5, 5.0, edge - 1e-6):
        assert dynamic_allowance("aashto-standard", span=span) == 0.30
    above = dynamic_allowance("aashto-standard", span=edge + 0.01)
    assert 0.2995 < above < 0.30  # continuous at the cap: no jump
    assert dynamic_allowance("aashto-standard", span=edge) == pytest.approx(0.30, abs=1e-12)


def test_aashto_standard_needs_a_valid_span():
    with pytest.raises(ValueError, match="span"):
        dynamic_allowance("aashto-standard")
    for bad in (0.0, -3.0, math.nan, math.inf, "30", True):
        with pytest.raises(ValueError, match="span"):
            dynamic_allowance("aashto-standard", span=bad)


# --------------------------------------------------------------------- CSA S6


def test_csa_s6_dla_by_number_of_axles():
    assert dynamic_allowance("csa-s6", n_axles=1) == 0.40
    assert dynamic_allowance("csa-s6", n_axles=2) == 0.30
    assert dynamic_allowance("csa-s6", n_axles=3) == 0.25
    assert dynamic_allowance("csa-s6", n_axles=5) == 0.25
    assert dynamic_allowance("csa-s6", n_axles=3.0) == 0.25  # an integral float is a count
    # 3.8.4.5.3 (c): axles 1 to 3 of the CL-W truck take the two-axle value
    assert dynamic_allowance("csa-s6", n_axles=3, axles_1_to_3=True) == 0.30


def test_csa_s6_refusals():
    with pytest.raises(ValueError, match="n_axles"):
        dynamic_allowance("csa-s6")
    for bad in (0, -1, 2.5, True, "2", math.nan):
        with pytest.raises(ValueError, match="n_axles"):
            dynamic_allowance("csa-s6", n_axles=bad)
    with pytest.raises(ValueError, match="axles_1_to_3"):
        dynamic_allowance("csa-s6", n_axles=2, axles_1_to_3=True)
    with pytest.raises(ValueError, match="axles_1_to_3"):
        dynamic_allowance("csa-s6", n_axles=3, axles_1_to_3="yes")
    with pytest.raises(ValueError, match="limit_state"):
        dynamic_allowance("csa-s6", n_axles=1, limit_state="deck-joints")


# --------------------------------------------------------------------- JTG D60


def _mu_jtg(f):
    """JTG D60-2015 4.3.2, written out here."""
    if f < 1.5:
        return 0.05
    if f <= 14.0:
        return 0.1767 * math.log(f) - 0.0157
    return 0.45


def test_jtg_d60_matches_published_examples():
    # exam solution to JTG D60-2015 4.3.2 item 5: f = 4.5 Hz -> mu = 0.25
    assert dynamic_allowance("jtg-d60", frequency=4.5) == pytest.approx(0.25, abs=5e-3)
    # impact-coefficient spreadsheet: f1 = 6.50 Hz -> u = 0.315
    assert dynamic_allowance("jtg-d60", frequency=6.50) == pytest.approx(0.315, abs=5e-4)


@pytest.mark.parametrize("f", [0.1, 1.0, 1.4999, 1.5, 2.0, 3.45, 8.0, 14.0, 14.0001, 40.0])
def test_jtg_d60_formula_and_bands(f):
    assert dynamic_allowance("jtg-d60", frequency=f) == pytest.approx(_mu_jtg(f), rel=1e-14)


def test_jtg_d60_band_edges_nearly_continuous():
    """The code's bands do not meet exactly; the jumps are small and known."""
    mu = lambda f: dynamic_allowance("jtg-d60", frequency=f)  # noqa: E731
    eps = 1e-9
    assert mu(1.5 - eps) == 0.05 and mu(14.0 + eps) == 0.45
    # at 1.5 Hz the formula gives 0.1767 ln 1.5 - 0.0157 = 0.05595: a step of 0.00595
    assert mu(1.5) - mu(1.5 - eps) == pytest.approx(0.1767 * math.log(1.5) - 0.0657,
                                                    abs=1e-12)
    assert 0.005 < mu(1.5) - mu(1.5 - eps) < 0.007
    # at 14 Hz it gives 0.45063: a step of 0.00063 down to 0.45
    assert 0.0005 < mu(14.0) - mu(14.0 + eps) < 0.0008
    # within the band, continuous and increasing
    f = np.linspace(1.5, 14.0, 200)
    values = np.array([mu(x) for x in f])
    assert np.all(np.diff(values) > 0)


def test_jtg_d60_needs_a_valid_frequency():
    with pytest.raises(ValueError, match="frequency"):
        dynamic_allowance("jtg-d60")
    for bad in (0.0, -2.0, math.nan, math.inf, None, "3 Hz", np.array([3.0, 4.0])):
        with pytest.raises(ValueError, match="frequency"):
            dynamic_allowance("jtg-d60", frequency=bad)


# --------------------------------------------------------------------- EN 1991-2 fatigue


def test_en1991_2_joint_factor_equation_4_7():
    # xcfem/xc's reference values for D = 0, 1, ..., 12 m
    ref = [1.3, 1.25, 1.2, 1.15, 1.1, 1.05, 1.0, 1, 1, 1, 1, 1, 1]
    got = [joint_factor(d) for d in range(13)]
    np.testing.assert_allclose(got, ref, rtol=0, atol=1e-12)
    # EN 1991-2:2023 Eq. (6.7) writes the same line: 1 + 0.3 (1 - D/6) >= 1
    for d in np.linspace(0.0, 10.0, 41):
        assert joint_factor(d) == pytest.approx(max(1 + 0.3 * (1 - d / 6), 1.0), abs=1e-12)
    for bad in (-0.1, math.nan, "2"):
        with pytest.raises(ValueError, match="distance_to_joint"):
            joint_factor(bad)


def test_en1991_2_fatigue_factor():
    kw = {"limit_state": "fatigue"}
    assert dynamic_allowance("en1991-2-fatigue", roughness="good", **kw) == pytest.approx(0.2)
    assert dynamic_allowance("en1991-2-fatigue", roughness="medium", **kw) == pytest.approx(0.4)
    # at the joint: phi_fat * 1.3 - 1
    assert dynamic_allowance("en1991-2-fatigue", roughness="good", distance_to_joint=0.0,
                             **kw) == pytest.approx(1.2 * 1.3 - 1)
    assert dynamic_allowance("en1991-2-fatigue", roughness="medium", distance_to_joint=3.0,
                             **kw) == pytest.approx(1.4 * 1.3 * (1 - 3 / 26) - 1)
    assert dynamic_allowance("en1991-2-fatigue", roughness="medium", distance_to_joint=8.0,
                             **kw) == pytest.approx(0.4)
    # span-independent (Figure B.1's span curves are not implemented)
    assert dynamic_allowance("en1991-2-fatigue", roughness="good", span=80.0, **kw) == \
        dynamic_allowance("en1991-2-fatigue", roughness="good", span=5.0, **kw)


def test_en1991_2_refusals():
    with pytest.raises(ValueError, match="roughness"):
        dynamic_allowance("en1991-2-fatigue", limit_state="fatigue")
    with pytest.raises(ValueError, match="roughness"):
        dynamic_allowance("en1991-2-fatigue", roughness="poor", limit_state="fatigue")
    # the default limit state is the code's only one, fatigue
    assert dynamic_allowance("en1991-2-fatigue", roughness="good") == dynamic_allowance(
        "en1991-2-fatigue", roughness="good", limit_state="fatigue")
    with pytest.raises(ValueError, match="limit_state"):
        dynamic_allowance("en1991-2-fatigue", roughness="good", limit_state="deck-joints")
    with pytest.raises(ValueError, match="distance_to_joint"):
        dynamic_allowance("en1991-2-fatigue", roughness="good", limit_state="fatigue",
                          distance_to_joint=-1.0)


# --------------------------------------------------------------------- the code table


def test_unknown_code_is_refused():
    for bad in ("eurocode", "", None, 3):
        with pytest.raises(ValueError, match="code"):
            dynamic_allowance(bad)


def test_every_code_names_its_sources_and_needs():
    assert set(codes.CODES) == {"aashto-lrfd", "aashto-standard", "csa-s6", "jtg-d60",
                                "en1991-2-fatigue"}
    for spec in codes.CODES.values():
        assert len(spec.sources) >= 2, spec.name
        assert spec.limit_states
        # each needed argument is refused when missing
        for need in spec.needs:
            with pytest.raises(ValueError, match=need):
                dynamic_allowance(spec.name, limit_state=spec.limit_states[0])


# --------------------------------------------------------------------- exceedance


def _result(daf, labels=None):
    """A Monte Carlo result holding the given DAF samples (the histories are dummies)."""
    daf = np.asarray(daf, dtype=float)
    n_out = daf.shape[1]
    t = np.linspace(0.0, 1.0, 3)
    z = np.zeros((3, n_out))
    labels = labels or tuple(f"node {o}" for o in range(n_out))
    return MonteCarloResult(t=t, mean=z, std=z, daf=daf, smooth=z, smooth_daf=np.ones(n_out),
                            static=z, output_labels=tuple(labels))


def _clopper_pearson(k, n, confidence):
    """The exact interval from the beta quantiles (Clopper & Pearson 1934), written out."""
    a = 1 - confidence
    low = 0.0 if k == 0 else stats.beta.ppf(a / 2, k, n - k + 1)
    high = 1.0 if k == n else stats.beta.ppf(1 - a / 2, k + 1, n - k)
    return low, high


def test_exceedance_counts_a_synthetic_result_exactly():
    n = 200
    rng = np.random.default_rng(3)
    col0 = np.r_[np.full(140, 1.10), np.full(60, 1.40)]      # 60 above 1.33
    col1 = np.r_[np.full(199, 1.20), 1.331]                  # 1 above 1.33
    col2 = np.full(n, 1.33)                                  # equal is not above: 0
    col3 = 1.0 + rng.uniform(0.0, 0.2, n)                    # none above 1.33
    daf = np.column_stack([rng.permutation(col0), rng.permutation(col1), col2, col3])
    res = exceedance(_result(daf), "aashto-lrfd", fit=False)
    assert res.threshold == pytest.approx(1.33) and res.allowance == 0.33
    np.testing.assert_array_equal(res.n_exceed, [60, 1, 0, 0])
    np.testing.assert_allclose(res.probability, [0.3, 0.005, 0.0, 0.0], rtol=0, atol=1e-15)
    for o, k in enumerate([60, 1, 0, 0]):
        low, high = _clopper_pearson(k, n, 0.95)
        assert res.low[o] == pytest.approx(low, abs=1e-10)
        assert res.high[o] == pytest.approx(high, abs=1e-10)
    assert res.low[2] == 0.0 and res.high[2] == pytest.approx(1 - 0.025 ** (1 / n))
    assert res.fitted is None and res.fits is None
    assert res.output_labels == ("node 0", "node 1", "node 2", "node 3")
    rows = res.rows()
    assert len(rows) == len(res) == 4 and rows[0]["n_exceed"] == 60
    assert rows[0]["output"] == "node 0" and "double_lognormal" not in rows[0]
    assert "node 0" in str(res) and "Clopper-Pearson" in str(res)


def test_exceedance_interval_covers_at_least_its_nominal_rate():
    """Exact intervals are conservative: coverage >= 0.95 (400 replicates as outputs)."""
    n, reps, p = 60, 400, 0.1
    u = np.random.default_rng(11).random((n, reps))
    daf = np.where(u < p, 1.5, 1.1)                      # exceeds 1.33 with probability p
    res = exceedance(daf, "aashto-lrfd", fit=False)
    cover = np.mean((res.low <= p) & (p <= res.high))
    # nominal 0.95, observed 0.9725; binomial SD of the rate sqrt(0.05 * 0.95 / 400) = 0.011
    assert cover >= 0.95 - 3 * 0.011


def test_exceedance_fitted_tail_recovers_a_known_double_lognormal():
    law = DoubleLogNormal(weight=np.array([0.6, 0.4]), mu=np.log([1.10, 1.25]),
                          sigma=np.array([0.05, 0.08]))
    x = law.rvs((5000, 1), seed=0)

    def truth(t):
        return float(np.sum(law.weight * stats.norm.sf((math.log(t) - law.mu) / law.sigma)))

    lrfd = exceedance(_result(x, ["midspan"]), "aashto-lrfd")
    en = exceedance(_result(x, ["midspan"]), "en1991-2-fatigue", roughness="medium",
                    limit_state="fatigue")
    # observed relative errors of the fitted tail (seed 0, 5000 samples): +1.8 % at 1.33,
    # -4.2 % at 1.40 (the binomial SE of the sample estimate is 4.6 % and 7.9 % there)
    assert lrfd.fitted[0] == pytest.approx(truth(1.33), rel=0.055)
    assert en.fitted[0] == pytest.approx(truth(1.40), rel=0.13)
    # the true probability lies inside the exact interval of the sample estimate
    for res, t in ((lrfd, 1.33), (en, 1.40)):
        assert res.low[0] <= truth(t) <= res.high[0]
        assert res.fits[0].n == 5000
        assert res.fitted[0] == pytest.approx(1 - res.fits[0].cdf(t), rel=1e-12)
    assert lrfd.rows()[0]["double_lognormal"] == lrfd.fitted[0]


def test_fitted_tail_is_summed_from_the_upper_tails():
    """Far beyond the samples 1 - cdf rounds to 0; the survival sum keeps the digits."""
    law = DoubleLogNormal(weight=np.array([0.5, 0.5]), mu=np.log([1.1, 1.2]),
                          sigma=np.array([0.05, 0.05]))
    sf = codes._survival(law, 2.0)
    exact = 0.5 * (stats.norm.sf(math.log(2 / 1.1) / 0.05) + stats.norm.sf(math.log(2 / 1.2)
                                                                           / 0.05))
    assert 1 - law.cdf(2.0) == 0.0 and sf == pytest.approx(exact, rel=1e-12) and sf > 0


def test_exceedance_refusals():
    good = _result(np.full((20, 2), 1.1) + np.linspace(0, 0.1, 20)[:, None])
    with pytest.raises(ValueError, match="code"):
        exceedance(good, "bs5400")
    with pytest.raises(ValueError, match="frequency"):
        exceedance(good, "jtg-d60")
    with pytest.raises(ValueError, match="frequency"):
        exceedance(good, "jtg-d60", frequency=math.nan)
    with pytest.raises(ValueError, match="span"):
        exceedance(good, "aashto-standard")
    with pytest.raises(ValueError, match="n_axles"):
        exceedance(good, "csa-s6")
    with pytest.raises(ValueError, match="roughness"):
        exceedance(good, "en1991-2-fatigue", limit_state="fatigue")
    with pytest.raises(ValueError, match="confidence"):
        exceedance(good, "aashto-lrfd", confidence=1.0)
    with pytest.raises(ValueError, match="fit"):
        exceedance(good, "aashto-lrfd", fit="no")
    with pytest.raises(ValueError, match="result"):  # a result without samples
        exceedance(_result(np.empty((0, 2))), "aashto-lrfd")
    with pytest.raises(ValueError, match="result"):
        exceedance(object(), "aashto-lrfd")
    bad = np.full((20, 2), 1.1)
    bad[3, 1] = np.nan
    with pytest.raises(ValueError, match="result"):
        exceedance(_result(bad), "aashto-lrfd", fit=False)
    with pytest.raises(ValueError, match="output_labels"):
        exceedance(np.full((20, 2), 1.2), "aashto-lrfd", fit=False, output_labels=["a"])
    # the fit needs >= 10 samples, not all equal: refused naming the output
    with pytest.raises(ValueError, match="result.*'node 0'.*fit=False"):
        exceedance(_result(np.full((20, 1), 1.2)), "aashto-lrfd")
