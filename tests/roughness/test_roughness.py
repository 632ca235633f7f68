"""Roughness PSDs and Shinozuka sampling against their targets (paper eqs. 1-3)."""

import numpy as np
import pytest
from scipy import integrate, signal

from bvi_nb import roughness as rg


def test_honda_psd_values_and_variance_closed_form():
    psd = rg.HondaPSD(a=2e-6, b=1.94, f_min=0.05, f_max=3.3)
    f = np.array([0.01, 0.05, 1.0, 3.3, 4.0])
    np.testing.assert_allclose(psd(f), [0.0, 2e-6 * 0.05**-1.94, 2e-6, 2e-6 * 3.3**-1.94, 0.0])
    numeric, _ = integrate.quad(lambda v: float(psd(v)), 0.05, 3.3, limit=200)
    assert psd.variance() == pytest.approx(numeric, rel=1e-8)
    # eq. (2): G(w) = G(f)/(2 pi), and it integrates to the same variance over w
    numeric_w, _ = integrate.quad(lambda w: float(psd.circular(w)), 2 * np.pi * 0.05,
                                  2 * np.pi * 3.3, limit=200)
    assert numeric_w == pytest.approx(psd.variance(), rel=1e-8)


def test_iso_psd_passes_through_gd0_and_classes():
    for cls, gd0 in rg.ISO8608_CLASSES.items():
        psd = rg.iso8608(cls)
        assert float(psd(0.1)) == pytest.approx(gd0)
        assert psd.iso_class() == cls
        assert float(psd(0.2)) == pytest.approx(gd0 / 4)  # waviness 2
    # band edges: geometric centre, limits at half and double, adjacent bands touch
    assert rg.iso_class_of(8e-6 * 1.0001) == "A"
    assert rg.iso_class_of(32e-6 * 0.9999) == "A"
    assert rg.iso_class_of(32e-6) == "B"
    assert rg.iso_class_of(128e-6) == "C"
    assert rg.iso_class_of(131072e-6 * 1.5) == "H"
    assert rg.iso8608("c") == rg.iso8608("C")


def test_honda_presets_map_onto_iso_classes():
    expected = {"very good": "A", "good": "B", "ordinary": "C", "damaged": "D"}
    for condition, cls in expected.items():
        psd = rg.honda(condition)
        assert psd.iso_class() == cls
        assert psd.gd0() == pytest.approx(rg.ISO8608_CLASSES[cls])
        assert psd.b == 1.94
    # one ISO class = factor 4 in PSD = factor 2 in standard deviation
    assert rg.honda("damaged").std() / rg.honda("ordinary").std() == pytest.approx(2.0)


@pytest.mark.parametrize(
    "call, match",
    [
        (lambda: rg.HondaPSD(a=-1e-6), "roughness coefficient a must be > 0"),
        (lambda: rg.HondaPSD(a=1e-6, f_min=3.0, f_max=1.0), "need f_min < f_max"),
        (lambda: rg.HondaPSD(a=1e-6, f_min=0.0), "f_min must be > 0"),
        (lambda: rg.ISO8608PSD(gd0=0.0), "gd0 must be > 0"),
        (lambda: rg.honda("excellent"), "unknown pavement condition"),
        (lambda: rg.iso8608("Z"), "unknown ISO 8608 class"),
        (lambda: rg.sample(rg.honda("good"), length=-1, dx=0.05, n_samples=2, seed=0),
         "length must be > 0"),
        (lambda: rg.sample(rg.honda("good"), length=10, dx=0.0, n_samples=2, seed=0),
         "dx must be > 0"),
        (lambda: rg.sample(rg.honda("good"), length=10, dx=0.05, n_samples=0, seed=0),
         "n_samples must be an integer >= 1"),
        (lambda: rg.sample(rg.honda("good"), length=10, dx=0.05, n_samples=2, seed=0,
                           method="fast"), "method must be 'fft' or 'sum'"),
    ],
)
def test_bad_input_raises_value_error(call, match):
    with pytest.raises(ValueError, match=match):
        call()


def test_aliasing_m_less_than_2n_is_an_error():
    # f_max = 3.3 cycle/m needs dx <= 1/(2*3.3) = 0.1515 m
    with pytest.raises(ValueError, match="aliasing"):
        rg.sample(rg.honda("good"), length=20, dx=0.2, n_samples=1, seed=0)
    rg.sample(rg.honda("good"), length=20, dx=0.15, n_samples=1, seed=0)


def test_period_shorter_than_length_is_an_error():
    with pytest.raises(ValueError, match="repeat"):
        rg.sample(rg.honda("good"), length=30, dx=0.05, n_samples=1, seed=0, n_terms=256)


def test_fft_equals_direct_sum_for_the_same_phases():
    psd = rg.honda("damaged")
    for n_terms in (None, 1000):
        a = rg.sample(psd, length=27, dx=0.05, n_samples=20, seed=7, n_terms=n_terms)
        b = rg.sample(psd, length=27, dx=0.05, n_samples=20, seed=7, n_terms=n_terms,
                      method="sum")
        scale_r, scale_s = np.abs(b.elevation).max(), np.abs(b.slope).max()
        assert np.abs(a.elevation - b.elevation).max() <= 1e-10 * scale_r
        assert np.abs(a.slope - b.slope).max() <= 1e-10 * scale_s


def test_slope_is_the_derivative_of_the_elevation():
    p = rg.sample(rg.honda("good"), length=10, dx=0.01, n_samples=3, seed=3)
    centred = (p.elevation[:, 2:] - p.elevation[:, :-2]) / (2 * 0.01)
    err = np.abs(centred - p.slope[:, 1:-1]).max() / np.abs(p.slope).max()
    assert err < (2 * np.pi * 3.3 * 0.01) ** 2 / 6  # central-difference truncation bound


def test_reproducible_and_chunks_regenerate_alone():
    psd = rg.honda("good")
    full = rg.sample(psd, length=30, dx=0.05, n_samples=12, seed=42)
    again = rg.sample(psd, length=30, dx=0.05, n_samples=12, seed=42)
    chunk = rg.sample(psd, length=30, dx=0.05, n_samples=5, seed=42, start=4)
    other = rg.sample(psd, length=30, dx=0.05, n_samples=12, seed=43)
    np.testing.assert_array_equal(full.elevation, again.elevation)
    np.testing.assert_array_equal(full.elevation[4:9], chunk.elevation)
    np.testing.assert_array_equal(full.slope[4:9], chunk.slope)
    assert not np.allclose(full.elevation, other.elevation)


@pytest.fixture(scope="module")
def many_profiles():
    psd = rg.honda("ordinary")
    return psd, rg.sample(psd, length=200, dx=0.1, n_samples=1000, seed=2026)


def test_sample_variance_and_mean_match_target(many_profiles):
    psd, p = many_profiles
    var = p.elevation.var()
    assert var == pytest.approx(psd.variance(), rel=0.03)
    # ensemble mean ~ 0 within a few standard errors (samples are independent)
    se = np.sqrt(psd.variance() / p.n_samples)
    assert np.abs(p.elevation.mean(axis=0)).max() < 5 * se


def test_welch_psd_matches_target_across_the_band(many_profiles):
    psd, p = many_profiles
    f, pxx = signal.welch(p.elevation, fs=1 / 0.1, nperseg=1024, axis=-1)
    estimate = pxx.mean(axis=0)  # one-sided PSD in m^2/(cycle/m), same as G(f)
    band = (f > 2 * psd.f_min) & (f < 0.8 * psd.f_max)
    rel = estimate[band] / psd(f[band]) - 1
    assert np.abs(rel).max() < 0.10


def test_profiles_at_interpolates_consistently():
    p = rg.sample(rg.honda("good"), length=20, dx=0.05, n_samples=4, seed=5)
    e, s = p.at(p.x[::7])
    np.testing.assert_allclose(e, p.elevation[:, ::7], atol=1e-15)
    np.testing.assert_allclose(s, p.slope[:, ::7], atol=1e-14)
    # between grid points: slope is the derivative of the interpolated elevation
    xq = np.linspace(1.0, 19.0, 500)
    h = 1e-6
    e_plus, _ = p.at(xq + h)
    e_minus, _ = p.at(xq - h)
    _, s_mid = p.at(xq)
    np.testing.assert_allclose((e_plus - e_minus) / (2 * h), s_mid, rtol=1e-5,
                               atol=1e-8 * np.abs(s_mid).max())
    # against the exact series on a 10x finer grid: same df = 1/(2 N dx) and the same
    # first N phases (sequential draws), so the fine profile is the same function
    n_terms = rg.default_n_terms(rg.honda("good"), 20, 0.05)
    fine = rg.sample(rg.honda("good"), length=20, dx=0.005, n_samples=4, seed=5,
                     n_terms=10 * n_terms)
    e_fine, s_fine = p.at(fine.x)
    assert np.abs(e_fine - fine.elevation).max() < 0.01 * fine.elevation.std()
    assert np.abs(s_fine - fine.slope).max() < 0.05 * fine.slope.std()
    with pytest.raises(ValueError, match="outside"):
        p.at(25.0)


def test_user_built_profile_one_sample():
    x = np.linspace(0, 10, 11)
    ramp = rg.Profiles(x, 0.01 * x, np.full(11, 0.01))
    assert ramp.elevation.shape == (1, 11)
    e, s = ramp.at([2.5, 7.25])
    np.testing.assert_allclose(e, [[0.025, 0.0725]])
    np.testing.assert_allclose(s, [[0.01, 0.01]])
    with pytest.raises(ValueError, match=r"elevation must have shape \(n_samples, 11\)"):
        rg.Profiles(x, np.zeros((2, 10)), np.zeros((2, 10)))


def test_iso_class_of_a_psd_given_at_another_reference_frequency():
    psd = rg.ISO8608PSD(gd0=64e-6, n0=0.2)  # G(0.1) = 64e-6 (0.1/0.2)^-2 = 256e-6: class C
    assert float(psd(0.1)) == pytest.approx(256e-6)
    assert psd.iso_class() == rg.iso_class_of(float(psd(0.1))) == "C"


def test_two_series_terms_are_the_minimum():
    psd = rg.HondaPSD(a=1e-6, f_min=0.05, f_max=0.1)
    two = rg.sample(psd, length=3.0, dx=1.0, n_samples=1, seed=0, n_terms=2)
    assert two.elevation.shape == (1, 4)
    with pytest.raises(ValueError, match="n_terms must be an integer >= 2"):
        rg.sample(psd, length=1.0, dx=1.0, n_samples=1, seed=0, n_terms=1)


@pytest.mark.parametrize("b", [1.0, 2.0, 2.5])
def test_variance_closed_form_for_other_exponents(b):
    psd = rg.HondaPSD(a=2e-6, b=b, f_min=0.05, f_max=3.3)  # b = 1 is the logarithmic case
    numeric, _ = integrate.quad(lambda v: float(psd(v)), 0.05, 3.3, limit=200)
    assert psd.variance() == pytest.approx(numeric, rel=1e-8)


def test_profile_grid_reaches_the_requested_length():
    p = rg.sample(rg.honda("good"), length=10.03, dx=0.05, n_samples=1, seed=0)
    assert p.x[-1] >= 10.03 > p.x[-2]  # the first grid point at or past the length
    assert p.x.size == 202
    exact = rg.sample(rg.honda("good"), length=10.0, dx=0.05, n_samples=1, seed=0)
    assert exact.x.size == 201 and exact.x[-1] == pytest.approx(10.0)


def test_user_profile_of_two_points_and_bad_grids():
    two = rg.Profiles([0.0, 1.0], [0.0, 0.01], [0.01, 0.01])
    np.testing.assert_allclose(two.at(0.5)[0], [0.005])  # (n_samples,) for a scalar x
    with pytest.raises(ValueError, match="at least 2 positions"):
        rg.Profiles([0.0], [0.0], [0.0])
    with pytest.raises(ValueError, match="1-D array"):
        rg.Profiles([[0.0, 1.0]], [0.0, 0.01], [0.01, 0.01])


def test_psd_guards_at_zero():
    with pytest.raises(ValueError, match="roughness coefficient a must be > 0"):
        rg.HondaPSD(a=0.0)
    with pytest.raises(ValueError, match="n0 must be > 0"):
        rg.ISO8608PSD(gd0=1e-5, n0=0.0)
    with pytest.raises(ValueError, match="f_max must be finite"):
        rg.HondaPSD(a=1e-6, f_min=0.05, f_max=np.inf)


def test_profiles_length_indexing_and_smooth():
    x = 2.0 + np.linspace(0.0, 6.0, 7)
    elevation = np.arange(21.0).reshape(3, 7) * 1e-3
    p = rg.Profiles(x, elevation, np.zeros((3, 7)))
    assert p.length == pytest.approx(6.0)
    np.testing.assert_array_equal(p[-1].elevation, elevation[2:])
    np.testing.assert_array_equal(p[-3].elevation, elevation[:1])
    smooth = rg.Profiles.smooth(10.0, dx=1.0)
    np.testing.assert_array_equal(smooth.x, np.arange(11.0))
    assert np.all(smooth.elevation == 0.0) and smooth.n_samples == 1
    for bad in ("elevation", "slope"):
        parts = {"elevation": np.zeros(7), "slope": np.zeros(7)}
        parts[bad][3] = np.nan
        with pytest.raises(ValueError, match="must be finite"):
            rg.Profiles(x, parts["elevation"], parts["slope"])


def test_cubic_profile_is_interpolated_exactly_up_to_its_ends():
    """A cubic road is in the Hermite space: elevation, slope and curvature are exact
    everywhere, the last grid interval and both end points included."""
    x = np.linspace(1.0, 4.0, 7)

    def road(s):
        return 1e-3 * (s**3 - 2 * s**2 + 0.5), 1e-3 * (3 * s**2 - 4 * s), 1e-3 * (6 * s - 4)

    r, slope, _ = road(x)
    p = rg.Profiles(x, r, slope)
    s = np.r_[1.0, 1.2, 3.6, 3.9, 4.0]
    e, sl = p.at(s)
    np.testing.assert_allclose(e[0], road(s)[0], rtol=1e-12, atol=1e-16)
    np.testing.assert_allclose(sl[0], road(s)[1], rtol=1e-12, atol=1e-16)
    np.testing.assert_allclose(p.curvature(s)[0], road(s)[2], rtol=1e-10, atol=1e-15)


@pytest.mark.parametrize("b", [0.0, -1.0, np.nan])
def test_exponent_guard(b):
    with pytest.raises(ValueError, match="exponent b must be (> 0|finite)"):
        rg.HondaPSD(a=1e-6, b=b)


@pytest.mark.parametrize("length, dx", [(30.0, 0.05), (5000.0, 0.1), (200.0, 0.01),
                                        (30.0, 1280 / 16384),  # 64/f_min = 2 N dx exactly
                                        (30.0, 0.065)])  # 64/f_min/(2 dx) = 1.2 * 8192
def test_default_n_terms_is_the_smallest_power_of_two(length, dx):
    psd = rg.honda("good")  # f_min = 0.05: 64 / f_min = 1280 m
    n = rg.default_n_terms(psd, length, dx)
    need = max(length, 64 / psd.f_min)
    assert n & (n - 1) == 0  # a power of two
    assert 2 * n * dx >= need > n * dx  # period 2 N dx long enough, N/2 would not be


def test_iso_class_table_and_bands():
    levels = np.array(list(rg.ISO8608_CLASSES.values()))
    np.testing.assert_allclose(levels, 16e-6 * 4.0 ** np.arange(8), rtol=1e-12)  # A .. H
    bands = list(rg.ISO8608_BANDS.values())
    for (lower, upper), level in zip(bands, levels, strict=True):
        assert lower == pytest.approx(level / 2) and upper in (pytest.approx(2 * level), np.inf)
    for (_, upper), (lower, _) in zip(bands[:-1], bands[1:], strict=True):
        assert upper == pytest.approx(lower)  # adjacent bands touch
    assert bands[-1][1] == np.inf
    for bad in (0.0, -1e-6, np.nan):
        with pytest.raises(ValueError, match="^gd0 must be (> 0|finite)"):
            rg.iso_class_of(bad)


def test_waviness_one_is_allowed():
    psd = rg.ISO8608PSD(gd0=1e-5, waviness=1.0)
    assert float(psd(0.2)) == pytest.approx(0.5e-5)
    with pytest.raises(ValueError, match="waviness must be > 0"):
        rg.ISO8608PSD(gd0=1e-5, waviness=0.0)


def test_band_guard_and_seed_guard():
    with pytest.raises(ValueError, match="need f_min < f_max"):
        rg.HondaPSD(a=1e-6, f_min=1.0, f_max=1.0)
    for seed in (-1, True, 1.5):
        with pytest.raises(ValueError, match="seed must be a non-negative int"):
            rg.sample(rg.honda("good"), length=10, dx=0.05, n_samples=1, seed=seed)


def test_amplitudes_follow_eq_3_for_every_term():
    psd = rg.honda("good")
    n_terms, dx = 8, 0.1  # df = 0.625 cycle/m: terms 1..5 inside the band
    df = 1 / (2 * n_terms * dx)
    f = np.arange(n_terms) * df
    expected = np.sqrt(2 * psd(f) * df)
    np.testing.assert_allclose(rg.amplitudes(psd, n_terms, dx), expected, rtol=1e-14)
    assert expected[0] == 0.0 and expected[1] > 0.0


def test_profiles_first_sample_default_grid_and_nyquist():
    x = np.linspace(0.0, 2.0, 5)  # dx = 0.5 m
    p = rg.Profiles(x, np.arange(10.0).reshape(2, 5), np.zeros((2, 5)))
    np.testing.assert_array_equal(p[0].elevation, p.elevation[:1])
    np.testing.assert_array_equal(p[1].elevation, p.elevation[1:])
    assert p.highest_frequency == pytest.approx(1.0)  # f_max unknown: 1/(2 dx)
    np.testing.assert_array_equal(rg.Profiles.smooth(3.0).x, [0.0, 1.0, 2.0, 3.0])  # dx = 1 m


def test_profiles_and_psds_are_frozen():
    import dataclasses

    p = rg.Profiles.smooth(3.0)
    with pytest.raises(dataclasses.FrozenInstanceError):
        p.f_max = 1.0
    with pytest.raises(dataclasses.FrozenInstanceError):
        rg.honda("good").a = 1.0
    with pytest.raises(dataclasses.FrozenInstanceError):
        rg.iso8608("C").gd0 = 1.0


def test_more_guards_at_their_boundaries():
    x = np.linspace(0.0, 1.0, 3)
    with pytest.raises(ValueError, match="f_max must be > 0"):
        rg.Profiles(x, np.zeros(3), np.zeros(3), f_max=0.0)
    with pytest.raises(ValueError, match="start must be an integer >= 0"):
        rg.sample(rg.honda("good"), length=10, dx=0.05, n_samples=1, seed=0, start=-1)
    with pytest.raises(ValueError, match="waviness must be > 0"):
        rg.ISO8608PSD(gd0=1e-5, waviness=-1.0)


def test_sampling_at_exactly_the_nyquist_spacing():
    """``dx = 1/(2 f_max)`` is allowed (M = 2N); the top series term is then in the band."""
    psd = rg.honda("good")
    dx = 1 / (2 * psd.f_max)
    fft = rg.sample(psd, length=20, dx=dx, n_samples=2, seed=1)
    direct = rg.sample(psd, length=20, dx=dx, n_samples=2, seed=1, method="sum")
    n_terms = rg.default_n_terms(psd, 20, dx)
    assert rg.amplitudes(psd, n_terms, dx)[-1] > 0
    # observed 5e-15 of the peak
    assert np.abs(fft.elevation - direct.elevation).max() < 1e-12 * np.abs(direct.elevation).max()


def test_samples_follow_the_documented_seeding_rule_term_by_term():
    """Sample k's phases are the first N uniforms on [0, 2 pi) of child k of SeedSequence(seed)
    (the module docstring): evaluate eq. (3) from them here, independently of the package
    (which draws only the phases up to the PSD's cut-off)."""
    psd, dx, seed = rg.honda("good"), 0.05, 17
    p = rg.sample(psd, length=12.0, dx=dx, n_samples=3, seed=seed, start=5)
    n_terms = rg.default_n_terms(psd, 12.0, dx)
    f = np.arange(n_terms) / (2 * n_terms * dx)
    amp = np.sqrt(2 * psd(f) / (2 * n_terms * dx))
    amp[0] = 0.0
    for i in range(3):
        child = np.random.SeedSequence(seed, spawn_key=(5 + i,))
        phi = np.random.default_rng(child).uniform(0.0, 2 * np.pi, n_terms)
        r = (amp[:, None] * np.cos(2 * np.pi * f[:, None] * p.x[None, :] + phi[:, None])).sum(0)
        # observed 2.6e-16 of the largest elevation (FFT against the direct sum)
        assert np.abs(r - p.elevation[i]).max() <= 1e-12 * np.abs(r).max()


def test_concatenated_profiles_keep_their_samples_in_order():
    psd = rg.honda("good")
    whole = rg.sample(psd, length=20, dx=0.05, n_samples=5, seed=2)
    parts = [rg.sample(psd, length=20, dx=0.05, n_samples=n, seed=2, start=s)
             for s, n in ((0, 2), (2, 3))]
    joined = parts[0].concatenate(parts[1:])
    np.testing.assert_array_equal(joined.elevation, whole.elevation)
    np.testing.assert_array_equal(joined.slope, whole.slope)
    other = rg.sample(psd, length=25, dx=0.05, n_samples=1, seed=2)
    with pytest.raises(ValueError, match="share the grid x"):
        whole.concatenate([other])
