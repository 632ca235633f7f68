"""Inputs checked at the door (issue 28): each bad call of the issue's list refused with a
``ValueError`` (a ``TypeError`` for an object of the wrong class: a bridge, a signal, a
spectrum) that names the argument, and each borderline valid call accepted with the right
numbers.

The modules here: bridge builders, damping laws and Bridge methods, PSDs, profiles and
tracks, fitting, fractiles, ``paper.calibrate_span`` and ``montecarlo.load``; then (the
audit of issue 28) every entry point that takes a bridge, the sweeps' own arguments, the
drive-by functions, the measured-profile readers, the IRI of plain arrays, the codes'
exceedance, and the inputs that were accepted and ignored (joints, girder sections,
defects before the road).
"""

import re
import tracemalloc
from decimal import Decimal, localcontext

import numpy as np
import pytest

from bvi_nb import bridges, fitting, fractiles, montecarlo, paper, roughness, validation
from bvi_nb.montecarlo.result import MonteCarloResult
from bvi_nb.simulate import SpeedProfile

E, NU, RHO = 3e10, 0.2, 2400.0
PLATE = dict(length=10.0, width=5.0, n_x=4, n_y=2, thickness=0.2, youngs_modulus=E,
             poisson_ratio=NU, density=RHO)
DECK = dict(length=10.0, width=5.0, n_x=4, n_y=2, slab_thickness=0.2, youngs_modulus=E,
            poisson_ratio=NU, density=RHO)
BEAM = dict(length=10.0, EI=1e9, mass_per_length=1e4, n_elements=6)


def _dafs(n=100, seed=0):
    return np.exp(np.random.default_rng(seed).normal(0.1, 0.05, n))


# ----------------------------------------------------------------- builders


@pytest.mark.parametrize("value", [None, "0.02", np.nan, 1.0, -0.01, True])
def test_beam_damping_ratio_is_named(value):
    with pytest.raises(ValueError, match="^damping_ratio must"):
        bridges.beam(**BEAM, damping_ratio=value)


@pytest.mark.parametrize("ratios", [(0.02,), (0.02, 0.02, 0.02), 0.02, None, "ab",
                                    (0.02, None), [[0.02, 0.02]]])
def test_plate_damping_ratios_must_be_two_numbers(ratios):
    with pytest.raises(ValueError, match="^damping_ratios must be a sequence of 2 real"):
        bridges.plate(**PLATE, damping_ratios=ratios)


def test_plate_poisson_ratio_is_named():
    for value in ("x", None, np.nan):
        with pytest.raises(ValueError, match="^poisson_ratio must"):
            bridges.plate(**(PLATE | dict(poisson_ratio=value)))


def test_damping_modes_beyond_the_model_name_the_modes_available():
    n_dof = bridges.plate(**PLATE).n_dof  # 17 free dofs on this 4 x 2 mesh
    with pytest.raises(ValueError, match=rf"^damping_modes=\(1, 999\): mode 999 does not exist; "
                                         rf"the model has {n_dof} modes"):
        bridges.plate(**PLATE, damping_ratios=(0.02, 0.02), damping_modes=(1, 999))
    for modes in ((1,), (1, 2.5), "12", (0, 2), None):
        with pytest.raises(ValueError, match="^damping_modes must"):
            bridges.plate(**PLATE, damping_modes=modes)
    # the last mode is accepted, and damps it as asked (xi_17 = 0.05 by construction)
    deck = bridges.plate(**PLATE, damping_ratios=(0.02, 0.02), damping_modes=(1, n_dof))
    assert deck.damping_ratios()[[0, -1]] == pytest.approx([0.02, 0.02], rel=1e-9)


def test_a_mesh_without_free_dofs_is_refused():
    with pytest.raises(ValueError, match="n_x=1 by n_y=1 elements with supports='all' has no "
                                         "free degree"):
        bridges.plate(**(PLATE | dict(n_x=1, n_y=1)), supports="all")
    with pytest.raises(ValueError, match="^supports must be one of"):
        bridges.plate(**PLATE, supports="sides")


@pytest.mark.parametrize("lines", [2, "23", None, (2.5,), (True,)])
def test_slab_girder_lines_must_be_a_sequence_of_integers(lines):
    with pytest.raises(ValueError, match="^girder_lines must be a sequence of integers"):
        bridges.slab_girder(**DECK, girder_lines=lines, girder_section=paper.GIRDER)


@pytest.mark.parametrize("rigidity, why", [
    (-np.eye(3), "eigenvalues are -1, -1, -1"),
    (np.diag([1e7, 1e7, -1.0]), "eigenvalues are -1, "),
    (np.array([[1e7, 2e7, 0], [2e7, 1e7, 0], [0, 0, 1e6]]), "eigenvalues are -1e"),
    (np.array([[1e7, 1e6, 0], [0, 1e7, 0], [0, 0, 1e6]]), "not symmetric"),
    (np.eye(2), r"got array\(\[\[1"),
    ("stiff", "got 'stiff'"),
])
def test_slab_girder_rigidity_must_be_symmetric_positive_definite(rigidity, why):
    with pytest.raises(ValueError, match=r"^rigidity must be a symmetric positive definite "
                                         rf"\(3, 3\) matrix \[N m\].*{why}"):
        bridges.slab_girder(**DECK, rigidity=rigidity)


def test_an_orthotropic_rigidity_is_accepted_as_given():
    d = np.array([[2e7, 3e6, 0.0], [3e6, 1e7, 0.0], [0.0, 0.0, 4e6]])
    deck = bridges.slab_girder(**DECK, rigidity=d)
    iso = bridges.slab_girder(**DECK)
    assert np.all(np.isfinite(deck.frequencies(3)))
    assert not np.allclose(deck.frequencies(3), iso.frequencies(3))


# ----------------------------------------------------------------- Bridge methods


@pytest.mark.parametrize("k", [np.nan, None, "3", 2.5, 0, 8, True])
def test_node_xy_names_the_node_number(k):
    with pytest.raises(ValueError, match="^k: node number must be an integer"):
        bridges.beam(**BEAM).node_xy(k)


def test_node_xy_accepts_integral_numbers():
    beam = bridges.beam(**BEAM)
    assert beam.node_xy(7.0) == beam.node_xy(np.int64(7)) == (10.0, 0.0)


def test_with_damping_refuses_a_law_of_the_wrong_shape_at_once():
    beam = bridges.beam(**BEAM)
    with pytest.raises(ValueError, match=r"^ratios must return one value per natural frequency"
                                         r".*got shape \(2,\)"):
        beam.with_damping(lambda f: [0.02, 0.02])
    with pytest.raises(ValueError, match="^ratios must return one value"):
        beam.with_damping(lambda f: 0.02)  # a single number is not one per mode
    with pytest.raises(ValueError, match=r"^ratios\(...\) must be one real number"):
        beam.with_damping(lambda f: ["a"] * f.size)
    law = beam.with_damping(lambda f: 0.01 + 0.001 * f)
    f = law.frequencies(4)
    np.testing.assert_array_equal(law.damping_ratios(4), 0.01 + 0.001 * f)


def test_a_law_that_changes_shape_later_is_named_at_the_crossing_modes():
    beam = bridges.beam(**(BEAM | dict(n_elements=20)))  # 40 dofs, with_damping tries 20
    law = beam.with_damping(lambda f: np.full(min(f.size, 20), 0.02))
    with pytest.raises(ValueError, match="^the damping law must return one value per natural"):
        law.damping_ratios(30)


# ----------------------------------------------------------------- damping laws


@pytest.mark.parametrize("args, match", [
    ((1.0, 10.0, None, 0.02), "^xi1 must be a real number"),
    ((1.0, 10.0, 0.02, "0.02"), "^xi2 must be a real number"),
    (("1", 10.0, 0.02, 0.02), "^f1 must be a real number in Hz, got '1'"),
    ((1.0, None, 0.02, 0.02), "^f2 must be a real number in Hz"),
    ((1.0, -np.inf, 0.02, 0.02), "^f2 must be finite"),
    ((np.inf, np.inf, 0.02, 0.02), "^f1 must be finite"),
])
def test_rayleigh_ratios_names_its_arguments(args, match):
    with pytest.raises(ValueError, match=match):
        bridges.rayleigh_ratios(*args)


def test_rayleigh_ratios_names_the_ratios_and_frequencies_that_break_the_bound():
    # alpha = 2 w1 w2 (xi1 w2 - xi2 w1) / (w2^2 - w1^2) < 0 when xi2/xi1 > f2/f1 = 1.1
    with pytest.raises(ValueError, match=r"xi1 = 0.001 at f1 = 1 Hz and xi2 = 0.5 at f2 = 1.1 "
                                         r"Hz: the mass-proportional coefficient alpha .*"
                                         r"xi2/xi1 <= f2/f1 = 1.1, i.e. xi2 <= 0.0011"):
        bridges.rayleigh_ratios(1.0, 1.1, 0.001, 0.5)
    # beta = 2 (xi2 w2 - xi1 w1) / (w2^2 - w1^2) < 0 when xi2/xi1 < f1/f2 = 0.1
    with pytest.raises(ValueError, match=r"beta .*xi2/xi1 >= f1/f2 = 0.1, i.e. xi2 >= 0.005"):
        bridges.rayleigh_ratios(1.0, 10.0, 0.05, 0.001)


def test_rayleigh_ratios_at_the_bound_is_one_coefficient_alone():
    """xi2/xi1 = f2/f1 exactly is stiffness-proportional damping (alpha = 0), f1/f2 is
    mass-proportional (beta = 0): both reproduce the two ratios."""
    stiff = bridges.rayleigh_ratios(2.0, 8.0, 0.01, 0.04)
    assert stiff.alpha == 0.0 and stiff.beta > 0
    np.testing.assert_allclose(stiff([2.0, 8.0]), [0.01, 0.04], rtol=1e-12)  # observed 0
    mass = bridges.rayleigh_ratios(2.0, 8.0, 0.04, 0.01)
    assert mass.beta == 0.0 and mass.alpha > 0
    np.testing.assert_allclose(mass([2.0, 8.0]), [0.04, 0.01], rtol=1e-12)


def test_mode_pinned_rayleigh_names_damping_ratios():
    with pytest.raises(ValueError, match=r"damping_ratios\[0\] = 0.001 at f\(mode 1\) = .* "
                                         r"alpha would be negative"):
        bridges.plate(**PLATE, damping_ratios=(0.001, 0.5))


@pytest.mark.parametrize("make, match", [
    (lambda: bridges.mass_proportional(None, 3.0), "^ratio must be a real number"),
    (lambda: bridges.stiffness_proportional(0.02, "3"), "^frequency_hz must be a real"),
    (lambda: bridges.RayleighDamping("1", 0.0), "^Rayleigh alpha must be a real number"),
    (lambda: bridges.rayleigh_coefficients(1.0, 2.0, None, 0.02), "^ratio_1 must be a real"),
    (lambda: bridges.rayleigh_coefficients(1.0, 1.0, 0.02, 0.02), "omega_1 = 1.0 and omega_2"),
])
def test_damping_laws_name_their_arguments(make, match):
    with pytest.raises(ValueError, match=match):
        make()


# ----------------------------------------------------------------- PSDs


def _exact_variance(coef, exponent, f_min, f_max):
    """``coef (f_max^p - f_min^p) / p`` (``coef ln(f_max/f_min)`` for ``p = 0``) in 60-digit
    decimal arithmetic, from the doubles given (an independent closed form)."""
    with localcontext() as ctx:
        ctx.prec = 60
        c, e, a, b = (Decimal(float(v)) if not isinstance(v, Decimal) else v
                      for v in (coef, exponent, f_min, f_max))
        p = 1 - e
        value = c * (b.ln() - a.ln()) if p == 0 else c * (b**p - a**p) / p
        return float(value)


def _iso_coefficient(gd0, waviness, n0):
    with localcontext() as ctx:
        ctx.prec = 60
        return Decimal(gd0) * Decimal(n0) ** Decimal(waviness)


@pytest.mark.parametrize("kwargs", [
    dict(a=1e300),  # near overflow: 1.7e301 m^2
    dict(a=1e-6, b=1 + 1e-5, f_min=1e-100, f_max=1e100),  # was 0.23 % off (exponent ~ 1)
    dict(a=1e-6, b=1 + 1e-9),
    dict(a=1e-6, b=1 - 3e-6, f_min=1e-150, f_max=1e150),
    dict(a=1e-6, b=1.0, f_min=1e-200, f_max=1e200),  # ratio f_max/f_min overflows
    dict(a=1e-300, b=0.5, f_min=1e-10, f_max=1e-9),  # near underflow: 4.3e-305 m^2
    dict(a=1e-6, b=1.94, f_min=0.05, f_max=0.05 * (1 + 1e-12)),  # was 6.9e-5 off (band 5e-14)
    dict(a=1e-6, b=1 + 2e-5, f_min=0.05, f_max=0.05 * (1 + 1e-8)),  # was 0.086 % off
    dict(a=1e-6, b=20.0, f_min=1e-15, f_max=3.3),
])
def test_honda_variance_is_the_closed_form_at_extremes(kwargs):
    psd = roughness.HondaPSD(**kwargs)
    exact = _exact_variance(psd.a, psd.b, psd.f_min, psd.f_max)
    # observed: at most 7.8e-15 (b = 1 + 2e-5 on a 5e-10 cycle/m band, in logarithms)
    assert psd.variance() == pytest.approx(exact, rel=3e-14)
    assert np.all(np.isfinite(psd(np.geomspace(psd.f_min, psd.f_max, 7))))


@pytest.mark.parametrize("kwargs", [
    dict(gd0=1e-6, waviness=1 + 1e-5, f_min=1e-100, f_max=1e100),
    dict(gd0=1e-6, waviness=1 + 2e-5, f_min=0.05, f_max=0.05 * (1 + 1e-10)),  # was 0.086 % off
    dict(gd0=1e-6, waviness=200.0),  # 2.5e50 m^2
    dict(gd0=1e-3, waviness=2.0, n0=10.0, f_min=1e-3, f_max=1e3),
    dict(gd0=1e200, waviness=0.1, n0=1e-100),
])
def test_iso_variance_is_the_closed_form_at_extremes(kwargs):
    psd = roughness.ISO8608PSD(**kwargs)
    coef = _iso_coefficient(psd.gd0, psd.waviness, psd.n0)
    exact = _exact_variance(coef, psd.waviness, psd.f_min, psd.f_max)
    assert psd.variance() == pytest.approx(exact, rel=3e-14)  # observed: at most 9.3e-15


@pytest.mark.parametrize("make, match", [
    (lambda: roughness.HondaPSD(a=1e308), r"HondaPSD with a = 1e\+308 .*a must be below"),
    (lambda: roughness.HondaPSD(a=1e-320), r"for this b, a must lie in 2.225e-308"),
    (lambda: roughness.HondaPSD(a=1e-6, b=80, f_min=1e-5), r"f_min\^-b .*\|b ln f_min\|"),
    (lambda: roughness.HondaPSD(a=1e-300, b=0.5, f_min=1e-300, f_max=1e-299),
     r"variance, about 10\^-449.4 m\^2.*a must be above"),
    (lambda: roughness.ISO8608PSD(gd0=1e-6, waviness=400), r"gd0 = 1e-06 and waviness = 400"),
    (lambda: roughness.ISO8608PSD(gd0=1e-6, waviness=2.0, n0=10.0 ** 300),
     r"ISO8608PSD with gd0 .*coefficient of G"),
])
def test_psd_parameters_beyond_double_precision_are_refused_by_name(make, match):
    with pytest.raises(ValueError, match=match):
        make()


# ----------------------------------------------------------------- profiles and tracks


@pytest.mark.parametrize("kwargs, match", [
    (dict(length=np.nan), "^length must be finite"),
    (dict(length=-5), "^length must be > 0 m, got -5"),
    (dict(length="27"), "^length must be a real number"),
    (dict(length=27.0, dx=0.0), "^dx must be > 0"),
    (dict(length=1e15, dx=1e-3), "smooth profile of length 1e\\+15 m with dx = 0.001 m would"),
])
def test_smooth_profile_names_length_and_dx(kwargs, match):
    with pytest.raises(ValueError, match=match):
        roughness.Profiles.smooth(**kwargs)


def test_smooth_profile_covers_the_length():
    for length, dx in ((27.0, 0.5), (1e-300, 1.0), (3.0, 10.0)):
        x = roughness.Profiles.smooth(length, dx).x
        assert x[0] == 0.0 and x[-1] >= length and x.size >= 2


PSD = roughness.honda("good")
TRACKS = dict(length=20.0, dx=0.1, n_samples=1, seed=0)


@pytest.mark.parametrize("coherence, match", [
    (lambda f: np.ones(3), r"^coherence must return one value per frequency: an array of shape "
                           r"\(8192,\) or a single number .*got shape \(3,\)"),
    (lambda f: np.full(f.shape, np.nan), "^coherence returned non-finite"),
    (lambda f: "high", r"^coherence\(...\) must be one real number"),
    (lambda f: 1.5 + 0 * f, r"^coherence\(f\) must return values in \[0, 1\]"),
])
def test_a_custom_coherence_is_checked_before_sampling(monkeypatch, coherence, match):
    def no_sampling(*args, **kwargs):
        raise AssertionError("sampled before the coherence was checked")

    monkeypatch.setattr(roughness.tracks, "sample", no_sampling)
    with pytest.raises(ValueError, match=match):
        roughness.sample_tracks(PSD, track=1.8, coherence=coherence, **TRACKS)


@pytest.mark.parametrize("track, match", [("1.8", "got '1.8'"), (None, "got None"),
                                          (0.0, "> 0 m"), (np.nan, "finite")])
def test_sample_tracks_names_track(track, match):
    with pytest.raises(ValueError, match=f"^track must .*{match}"):
        roughness.sample_tracks(PSD, track=track, **TRACKS)
    with pytest.raises(ValueError, match="^track must"):
        roughness.isotropic_coherence([0.1, 1.0], track)


def test_a_scalar_coherence_stands_for_every_frequency():
    half = roughness.sample_tracks(PSD, track=1.8, coherence=lambda f: 0.5, **TRACKS)
    same = roughness.sample_tracks(PSD, track=1.8, coherence=lambda f: np.full(f.shape, 0.5),
                                   **TRACKS)
    np.testing.assert_array_equal(half.right.elevation, same.right.elevation)


# ----------------------------------------------------------------- fitting and fractiles


@pytest.mark.parametrize("samples", ["abc", None, ["1.1", "1.2"], [1.1, None], {1.1, 1.2}])
def test_fit_names_the_samples(samples):
    with pytest.raises(ValueError, match="^fit_double_lognormal: samples must be"):
        fitting.fit_double_lognormal(samples)


def test_fit_n_starts_has_a_stated_maximum():
    with pytest.raises(ValueError, match=f"^n_starts must be an integer between 1 and "
                                         f"{fitting.MAX_STARTS}, got 10000000"):
        fitting.fit_double_lognormal(_dafs(), n_starts=10**7)
    assert np.isfinite(fitting.fit_double_lognormal(_dafs(40), n_starts=fitting.MAX_STARTS).loglik)


@pytest.mark.parametrize("x0", [1.0, 3.0, 5.0, 0.7, 1e-7, 1e5])
def test_samples_one_ulp_apart_are_fitted(x0):
    """The documented floor is 'not all identical': samples a unit in the last place apart
    (ptp 4.4e-16 at DAF 2..4) are fitted, with finite parameters inside the samples' range."""
    x = np.full(20, x0)
    x[::2] = np.nextafter(x0, 2 * x0)
    if x0 == 3.0:
        assert np.ptp(x) == 4.440892098500626e-16
    for fit in (fitting.fit_double_lognormal(x), fitting.fit_lognormal(x)):
        for value in (fit.mu, fit.sigma, fit.loglik, fit.aic, fit.ks):
            assert np.all(np.isfinite(value))
        assert np.all(np.asarray(fit.sigma) > 0)
        median = float(fit.ppf(0.5))
        assert x.min() * (1 - 1e-12) <= median <= x.max() * (1 + 1e-12)
    table = fitting.compare_fits(x)
    assert table["double log-normal"]["applicable"] and table["log-normal"]["applicable"]


@pytest.mark.parametrize("kwargs, match", [
    (dict(seed=-1), "^seed must be a non-negative int, got -1"),
    (dict(seed=1.5), "^seed must be"),
    (dict(fit="no"), "^fit must be True or False"),
    (dict(confidence=1.0), r"^confidence must lie in \(0, 1\)"),
    (dict(probabilities="0.9"), "^probabilities must be"),
    (dict(output_labels="node 38"), "^output_labels must be a sequence"),
])
def test_daf_fractiles_names_its_arguments(kwargs, match):
    with pytest.raises(ValueError, match=match):
        fractiles.daf_fractiles(_dafs(), **kwargs)


def test_daf_fractiles_checks_the_bootstrap_memory_before_allocating():
    with pytest.raises(ValueError, match=r"^daf_fractiles with n_bootstrap=1000000000 .* would "
                                         r"need about 74.6 GiB, more than the memory limit"):
        fractiles.daf_fractiles(_dafs(), n_bootstrap=10**9)


def test_the_bootstrap_memory_estimate_is_what_numpy_allocates():
    x = _dafs(400)
    fractiles.daf_fractiles(x, n_bootstrap=10, fit=False)  # imports and caches first
    tracemalloc.start()
    fractiles.daf_fractiles(x, n_bootstrap=20000, fit=False)
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    ratio = peak / fractiles.bootstrap_bytes(400, 5, 20000)
    assert 0.5 < ratio < 1.5  # observed 0.98


def test_fit_checks_in_ks_critical_value_and_rvs():
    fit = fitting.fit_double_lognormal(_dafs())
    with pytest.raises(ValueError, match="^seed must be"):
        fitting.ks_critical_value(fit, 30, seed=-1)
    with pytest.raises(ValueError, match=r"^level must lie in \(0, 0.5\), got 0.7"):
        fitting.ks_critical_value(fit, 30, level=0.7)
    with pytest.raises(ValueError, match="^level must be a real number, got '0.05'"):
        fitting.ks_critical_value(fit, 30, level="0.05")
    with pytest.raises(ValueError, match="^n_samples must be an integer >= 10"):
        fitting.ks_critical_value(fit, 5)
    with pytest.raises(ValueError, match="^size must be an integer"):
        fit.rvs(2.5)
    with pytest.raises(ValueError, match="^q must be"):
        fit.ppf("median")


# ----------------------------------------------------------------- calibrate_span, load


def test_calibrate_span_names_target_hz():
    with pytest.raises(ValueError, match="^target_hz must be a real number in Hz, got '3.45'"):
        paper.calibrate_span("3.45")


def test_calibrate_span_states_the_range_the_bracket_reaches():
    f_60 = paper.deck(60.0).frequencies(1)[0]
    f_10 = paper.deck(10.0).frequencies(1)[0]
    reach = re.escape(f"f_1 = {f_60:.4g} Hz (60 m) to {f_10:.4g} Hz (10 m)")
    for target in (1000.0, 0.5 * f_60):
        with pytest.raises(ValueError, match=f"^target_hz = {target:g} Hz is outside the range "
                                             f"the 10-60 m span bracket reaches: {reach}"):
            paper.calibrate_span(target)


def _result():
    return MonteCarloResult(t=np.zeros(3), mean=np.zeros((3, 1)), std=np.zeros((3, 1)),
                            daf=np.ones((4, 1)), smooth=np.zeros((3, 1)),
                            smooth_daf=np.ones(1), static=np.zeros((3, 1)),
                            output_labels=("a",), inputs={"n_samples": 4})


def test_load_says_a_pickle_is_not_a_bvi_nb_result(tmp_path):
    path = _result().save(tmp_path / "ok.npz")
    with np.load(path) as data:
        arrays = {name: data[name] for name in data.files}
    arrays["mean"] = arrays["mean"].astype(object)
    np.savez(tmp_path / "pickled.npz", **arrays)
    with pytest.raises(ValueError, match=r"pickled.npz is not a bvi_nb result: its array 'mean' "
                                         r"holds pickled Python objects"):
        montecarlo.load(tmp_path / "pickled.npz")
    np.savez(tmp_path / "foreign.npz", x=np.array([{"a": 1}], dtype=object))
    with pytest.raises(ValueError, match="foreign.npz is not a bvi_nb result: it lacks"):
        montecarlo.load(tmp_path / "foreign.npz")
    with pytest.raises(ValueError, match="^path must be a file name"):
        montecarlo.load(None)
    assert montecarlo.load(path).output_labels == ("a",)


# ----------------------------------------------------------------- the helpers themselves


def test_validation_messages_name_the_value_and_what_is_allowed():
    with pytest.raises(ValueError, match=r"^w must lie in \(0, 1\], got 0"):
        validation.interval("w", 0, 0, 1, closed=(False, True))
    with pytest.raises(ValueError, match=r"^v must be a sequence of at least 2 real numbers in m, "
                                         r"got \[1.0\] \(list of 1\)"):
        validation.reals("v", [1.0], min_length=2, unit="m")
    with pytest.raises(ValueError, match=r"^m must hold integers between 1 and 3, got \(1, 4\)"):
        validation.integers("m", (1, 4), minimum=1, maximum=3)
    with pytest.raises(ValueError, match="^g must be callable, got 3"):
        validation.function_values("g", 3, np.zeros(2))
    assert validation.seed("s", np.random.SeedSequence(1), sequence=True).entropy == 1
    assert validation.integers("m", np.array([1, 2])) == (1, 2)
    np.testing.assert_array_equal(validation.array("a", [[1, 2]], ndim=2), [[1.0, 2.0]])


# ----------------------------------------------------------------- found by a sweep of bad values
# (every argument of every public function of these modules given None, a string, NaN,
# infinities, a wrong sign, True, a list, a complex number, a dict or 2.5)


@pytest.mark.parametrize("make, match", [
    (lambda: bridges.classify_mode(bridges.beam(**BEAM), 0.5), "^index must be an integer"),
    (lambda: bridges.classify_mode(bridges.beam(**BEAM), 12), "^index must be an integer "
                                                              "between 0 and 11"),
    (lambda: bridges.classify_mode(bridges.beam(**BEAM), 0, n_points=None), "^n_points must"),
    (lambda: bridges.ModalDamping(None), "^ModalDamping: damping ratios must be an array"),
    (lambda: bridges.beam(**BEAM).contact_matrix([1.0], derivative=True),
     "^derivative must be 0, 1 or 2"),
    (lambda: bridges.beam(**BEAM).node_at(1.0, tol=-1.0), "^tol must be > 0"),
    (lambda: bridges.beam(**BEAM).shape_rows("middle"), "^x must be an array"),
    (lambda: bridges.plate(**PLATE).check_lane(None), "^lane_y must be a real number"),
    (lambda: PSD(1j), "^f must be an array of real numbers in cycle/m"),
    (lambda: PSD.circular({}), "^omega must be an array"),
    (lambda: PSD.gd0(0.0), "^n0 must be > 0"),
    (lambda: roughness.iso_class_of(None), "^gd0 must be a real number"),
    (lambda: roughness.sample_tracks(PSD, track=1.8, start=0.5, **TRACKS), "^start must be"),
    (lambda: fitting.tied_models(None), "^comparison must be a FitComparison"),
    (lambda: fractiles.daf_fractiles(_dafs(), output_labels=3), "^output_labels must be a seq"),
    (lambda: fractiles.daf_fractiles(_dafs(5)), "^fit=True fits a double log-normal, which "
                                               "needs at least 10 samples; daf has 5"),
    (lambda: paper.deck(refinement=np.inf), "^refinement must be an integer"),
    (lambda: paper.deck(diaphragm=None), "^diaphragm must be a BeamSection"),
    (lambda: paper.bridge(damping=np.nan), r"^damping, a second frequency f2 \[Hz\], must exceed"),
    (lambda: paper.bridge(damping=2.5), r"^damping, a second frequency f2 \[Hz\], must exceed "
                                        r"the first 3.45 Hz"),
])
def test_more_public_calls_name_their_arguments(make, match):
    with pytest.raises(ValueError, match=match):
        make()


@pytest.mark.parametrize("call", [
    lambda m: bridges.classify_mode(m, 0),
    lambda m: paper.with_damping(m),
    lambda m: bridges.rayleigh_at_modes(m, (0.02, 0.02), (1, 2)),
])
@pytest.mark.parametrize("value", [None, "x", np.nan, -1])
def test_a_model_that_is_not_a_bridge_is_a_type_error_naming_model(call, value):
    with pytest.raises(TypeError, match="^model must be a bvi_nb.bridges.Bridge, got "):
        call(value)


def test_save_names_path_and_overwrite(tmp_path):
    result = _result()
    with pytest.raises(ValueError, match="^path must be a file name"):
        result.save(None)
    path = result.save(tmp_path / "r.npz")
    with pytest.raises(ValueError, match="^overwrite must be True or False, got 0.0"):
        result.save(path, overwrite=0.0)
    assert result.save(path, overwrite=True) == path


# ----------------------------------------------------------------- crossings and sweeps


def test_a_wheel_off_the_deck_is_named_with_its_axle_and_position():
    from bvi_nb import simulate, vehicles

    deck = paper.bridge()
    with pytest.raises(ValueError, match=r"^the right wheel of axle 1 of vehicle .* runs at "
                                         r"y = -0\.415 m, off the deck"):
        simulate.crossing(deck, vehicles.hs20_truck(roll=True), speed=20.0, lane_y=0.5)


def test_a_step_just_above_its_limit_is_printed_with_the_digits_that_show_it():
    from bvi_nb import simulate, vehicles

    # f1 = 100.0007 Hz: dt = 1e-3 s is 9.99993 steps per period, just short of 10
    beam = bridges.beam(10.0, 1e9, 1e4, 6)
    scale = (100.0007 / beam.frequencies(1)[0]) ** 2
    stiff = bridges.beam(10.0, 1e9 * scale, 1e4, 6)
    with pytest.raises(ValueError, match=r"dt = 0\.001 s gives 9\.99993 steps .* need dt <= "
                                         r"T/10 = 0\.00099999 s"):
        simulate.crossing(stiff, vehicles.MovingForce(1e5), speed=10.0, dt=1e-3, n_modes=1)


@pytest.mark.parametrize("name", ["speed_sweep", "exact_sd_sweep"])
def test_a_sweep_refuses_a_callback_that_cannot_be_called_before_any_work(name):
    from bvi_nb import sweep, vehicles

    keywords = {"n_samples": 0, "seed": 0} if name == "speed_sweep" else {}
    with pytest.raises(ValueError, match="^callback must be None or a callable"):
        getattr(sweep, name)(bridges.beam(**BEAM), vehicles.MovingForce(1e5),
                             roughness.honda("good"), [10.0], callback=5, **keywords)


# ----------------------------------------------------------------- a bridge at every entry point


def _entry_points():
    from bvi_nb import driveby, moments, outputs, simulate, sweep, vehicles
    from bvi_nb.outputs import Output

    car, psd = vehicles.Oscillator(1e4, 1e4, 1e6), roughness.honda("good")
    return {
        "crossing": lambda b: simulate.crossing(b, car, speed=20.0),
        "montecarlo.run": lambda b: montecarlo.run(b, car, psd, n_samples=2, seed=0,
                                                   speed=20.0),
        "response_statistics": lambda b: moments.response_statistics(b, car, psd, speed=20.0),
        "speed_sweep": lambda b: sweep.speed_sweep(b, car, psd, [20.0], n_samples=2, seed=0),
        "exact_sd_sweep": lambda b: sweep.exact_sd_sweep(b, car, psd, [20.0]),
        "speed_parameter": lambda b: sweep.speed_parameter(b, 20.0),
        "path_length": lambda b: simulate.path_length(b, car),
        "default_dt": lambda b: simulate.default_dt(b, car, speed=20.0),
        "influence_line": lambda b: simulate.influence_line(b, Output("moment", x=5.0), [1.0]),
        "default_outputs": lambda b: outputs.default_outputs(b, None),
        "span_load_effects": lambda b: outputs.span_load_effects(b),
        "campaign": lambda b: driveby.campaign(b, car, speeds=(5.0, 10.0), n_passes=1,
                                               band=(1.0, 2.0)),
    }


@pytest.mark.parametrize("entry", list(_entry_points()))
@pytest.mark.parametrize("value", [None, "x", np.nan, -1])
def test_every_entry_point_names_a_bridge_that_is_not_one(entry, value):
    with pytest.raises(TypeError, match="^bridge must be a bvi_nb.bridges.Bridge, got "):
        _entry_points()[entry](value)


def test_the_bridge_check_knows_where_the_class_lives():
    """:func:`validation.bridge` finds the class by name (it cannot import it): the name
    must be the class's, and a subclass passes as ``isinstance`` would let it."""
    assert validation.BRIDGE_CLASS == (bridges.Bridge.__module__, bridges.Bridge.__qualname__)
    beam = bridges.beam(**BEAM)
    assert validation.bridge("bridge", beam) is beam

    class Mine(bridges.Bridge):
        pass

    mine = object.__new__(Mine)
    assert validation.bridge("bridge", mine) is mine


# ----------------------------------------------------------------- the sweeps' own arguments


@pytest.mark.parametrize("kwargs, match", [
    (dict(n_samples="x"), "^n_samples must be an integer, got 'x'"),
    (dict(n_samples=np.nan), "^n_samples must be an integer, got nan"),
    (dict(n_samples=2.5), "^n_samples must be an integer, got 2.5"),
    (dict(n_samples=-1), "^n_samples must be an integer >= 0, got -1"),
    (dict(lane_y="x"), "^lane_y must be a real number in m, got 'x'"),
    (dict(lane_y=np.nan), "^lane_y must be finite"),
    (dict(n_modes=2.7), "^n_modes must be an integer, got 2.7"),
])
def test_speed_sweep_names_its_arguments_before_any_work(kwargs, match):
    from bvi_nb import sweep, vehicles

    args = dict(n_samples=2, seed=0) | kwargs
    with pytest.raises(ValueError, match=match):
        sweep.speed_sweep(bridges.beam(**BEAM), vehicles.MovingForce(1e5),
                          roughness.honda("good"), [10.0], **args)


@pytest.mark.parametrize("kwargs, match", [
    (dict(lane_y="x"), "^lane_y must be a real number in m, got 'x'"),
    (dict(n_modes=2.7), "^n_modes must be an integer, got 2.7"),
    (dict(n_modes=3, nodes=[5.7]), "^nodes: node number must be an integer, got 5.7"),
])
def test_exact_sd_sweep_names_its_arguments_before_any_work(kwargs, match):
    from bvi_nb import sweep, vehicles

    with pytest.raises(ValueError, match=match):
        sweep.exact_sd_sweep(bridges.beam(**BEAM), vehicles.MovingForce(1e5),
                             roughness.honda("good"), [10.0], **kwargs)


def test_speed_sweep_accepts_integral_counts_and_numpy_lanes():
    from bvi_nb import sweep, vehicles

    beam, force = bridges.beam(**BEAM), vehicles.MovingForce(1e5)
    ref = sweep.speed_sweep(beam, force, None, [10.0], n_samples=0, seed=0, n_modes=3)
    res = sweep.speed_sweep(beam, force, None, [10.0], n_samples=np.float64(0.0), seed=0,
                            n_modes=3.0, lane_y=np.float64(0.0))
    assert res.n_samples == 0
    np.testing.assert_array_equal(res.smooth_daf, ref.smooth_daf)


@pytest.mark.parametrize("alpha", ["x", None, [0.1, "a"], np.nan])
def test_fryba_daf_names_alpha(alpha):
    from bvi_nb import sweep

    with pytest.raises(ValueError, match="^alpha must be"):
        sweep.fryba_daf(alpha)


# ----------------------------------------------------------------- this round's functions
# (drive-by, measured profiles, IRI, code exceedance: the same standard as the rest)


@pytest.fixture(scope="module")
def passage():
    from bvi_nb import simulate, vehicles

    car = vehicles.Oscillator(1220.0, 0.0, 1220.0 * (2 * np.pi) ** 2)
    return simulate.crossing(bridges.beam(25.0, 2.87e9, 2303.0, 10), car, speed=10.0,
                             n_modes=1)


@pytest.mark.parametrize("seed, match", [
    (-1, "^seed must be a non-negative int, got -1"),
    ("x", "^seed must be a non-negative int, got 'x'"),
    (2.5, "^seed must be a non-negative int, got 2.5"),
])
def test_contact_point_noise_names_seed(passage, seed, match):
    with pytest.raises(ValueError, match=match):
        passage.contact_point_response(snr_db=20, seed=seed)


def test_measured_names_a_signal_that_is_not_one():
    from bvi_nb.simulate.contact_point import measured

    with pytest.raises(TypeError, match="^sig must be a bvi_nb.simulate.VehicleSignal, got"):
        measured(None, snr_db=20, seed=0)


@pytest.mark.parametrize("value", [None, "x", 3.0])
def test_driveby_names_arguments_of_the_wrong_kind(passage, value):
    from bvi_nb import driveby

    with pytest.raises(TypeError, match="^sig must be a bvi_nb.simulate.VehicleSignal"):
        driveby.spectrum(value)
    with pytest.raises(TypeError, match="^spec must be a bvi_nb.driveby.Spectrum"):
        driveby.identify_frequency(value, (2.0, 4.0))
    estimate = driveby.FrequencyEstimate(np.array([2.8, 2.9]), (2.0, 4.0), 0.1)
    with pytest.raises(TypeError, match="^healthy must be a bvi_nb.driveby.FrequencyEstimate"):
        driveby.detection_probability(value, estimate, n_passes=5)
    with pytest.raises(TypeError, match="^damaged must be a bvi_nb.driveby.FrequencyEstimate"):
        driveby.detection_probability(estimate, value, n_passes=5)


@pytest.mark.parametrize("window", [None, 3, "nonsense", ("tukey", 0.5)])
def test_spectrum_names_window(passage, window):
    from bvi_nb import driveby

    with pytest.raises(ValueError, match="^window must be the name of a scipy.signal window"):
        driveby.spectrum(passage.vehicle_response(0), window=window)


@pytest.mark.parametrize("band", [None, "ab", (2.0,), (2.0, np.nan), (4.0, 2.0), (-1.0, 2.0),
                                  (2.0, 3.0, 4.0)])
def test_spectrum_and_identify_frequency_name_band(passage, band):
    from bvi_nb import driveby

    sig = passage.vehicle_response(0)
    if band is not None:  # None is spectrum's default: no band
        with pytest.raises(ValueError, match="^band must"):
            driveby.spectrum(sig, band=band)
    with pytest.raises(ValueError, match="^band must"):
        driveby.identify_frequency(driveby.spectrum(sig), band)


def test_a_good_window_and_band_give_the_same_numbers_as_before(passage):
    """The checks let through what scipy took: the same PSD as scipy.signal.welch."""
    from scipy import signal as sps

    from bvi_nb import driveby

    sig = passage.vehicle_response(0)
    spec = driveby.spectrum(sig, window="hamming", band=(1, 5))
    f, p = sps.welch(sig.values, fs=sig.sampling_rate, window="hamming",
                     nperseg=sig.values.shape[1], noverlap=sig.values.shape[1] // 2,
                     nfft=8 * sig.values.shape[1], detrend="linear", axis=1)
    keep = (f >= 1) & (f <= 5)
    np.testing.assert_array_equal(spec.psd, p[:, keep])


@pytest.mark.parametrize("call", [roughness.read_profile_csv, roughness.read_erd])
@pytest.mark.parametrize("path", [None, 3, ""])
def test_measured_profile_readers_name_path(call, path):
    with pytest.raises(ValueError, match="^path must be a file name"):
        call(path)


@pytest.mark.parametrize("x, elevation, match", [
    (np.linspace(0, 10, 11), "x", "^elevation must be an array of real numbers in m"),
    (np.linspace(0, 10, 11), None, "^elevation must be an array"),
    ("x", np.zeros(11), "^x must be an array of real numbers in m"),
    ([0.0, "a"], np.zeros(2), "^x must be an array"),
])
def test_iri_from_elevation_names_its_arrays(x, elevation, match):
    from bvi_nb import iri

    with pytest.raises(ValueError, match=match):
        iri.iri_from_elevation(x, elevation)


@pytest.mark.parametrize("labels", [-1, "x", 2.5, {"a": 1}])
def test_exceedance_names_output_labels(labels):
    from bvi_nb import codes

    with pytest.raises(ValueError, match="^output_labels must be a sequence of labels"):
        codes.exceedance(_dafs(), "aashto-lrfd", fit=False, output_labels=labels)
    for given, labels in ((None, ("output 0",)), (np.array(["mid"]), ("mid",))):
        assert codes.exceedance(_dafs(), "aashto-lrfd", fit=False,
                                output_labels=given).output_labels == labels


@pytest.mark.parametrize("roughness_", [[1.0, 2.0], {}, 1.2, "poor"])
def test_dynamic_allowance_names_roughness_of_any_kind(roughness_):
    """Found by tests/test_properties.py: a list gave "unhashable type: 'list'"."""
    from bvi_nb import codes

    with pytest.raises(ValueError, match="^roughness must be one of"):
        codes.dynamic_allowance("en1991-2-fatigue", limit_state="fatigue", roughness=roughness_)


def test_a_band_between_the_bins_is_named(passage):
    """Found by tests/test_properties.py: spectrum returned no frequencies, and
    identify_frequency then failed with an IndexError while writing its message."""
    from bvi_nb import driveby

    sig = passage.vehicle_response(0)
    spec = driveby.spectrum(sig, pad=1)
    step = spec.f[1] - spec.f[0]
    between = (spec.f[3] + 0.25 * step, spec.f[3] + 0.5 * step)
    with pytest.raises(ValueError, match="^band must hold at least one frequency"):
        driveby.spectrum(sig, pad=1, band=between)
    one = driveby.spectrum(sig, pad=1, band=(spec.f[3] - 0.25 * step, spec.f[3] + 0.25 * step))
    assert one.f.size == 1
    with pytest.raises(ValueError, match=r"^band must be .* \(1 frequency\(ies\)\)"):
        driveby.identify_frequency(one, (0.0, spec.f[-1]))


# ----------------------------------------------------------------- silent accepts (audit 28)


@pytest.mark.parametrize("joints", ["x", np.nan, -1, 2.5])
@pytest.mark.parametrize("build", [
    lambda j: bridges.beam(**BEAM, joints=j),
    lambda j: bridges.beam(spans=(10.0,), EI=1e9, mass_per_length=1e4, n_elements=6, joints=j),
    lambda j: bridges.plate(**PLATE, joints=j),
    lambda j: bridges.slab_girder(**DECK, joints=j),
])
def test_joints_of_the_wrong_kind_are_refused_on_one_span_too(build, joints):
    with pytest.raises(ValueError, match="^joints must be a Joint"):
        build(joints)


def test_joints_with_length_and_supports_are_refused_not_ignored():
    supports = [bridges.Support(0.0), bridges.Support(5.0), bridges.Support(10.0)]
    with pytest.raises(ValueError, match="^joints cut the deck over the interior supports of "
                                         r"spans="):
        bridges.beam(**BEAM, supports=supports, joints=bridges.Joint(step=0.01))
    # no cut asked (None per interior support, or a Joint on a single span): as before
    one = bridges.beam(**BEAM)
    for joints in ((None,), []):
        kept = bridges.beam(**BEAM, supports=supports, joints=joints if joints else None)
        assert kept.n_dof == bridges.beam(**BEAM, supports=supports).n_dof
    assert bridges.beam(**BEAM, joints=bridges.Joint()).frequencies(3) == pytest.approx(
        one.frequencies(3), rel=1e-12)


@pytest.mark.parametrize("section", ["x", 3.0, {"area": 1.0}])
def test_slab_girder_names_a_girder_section_of_the_wrong_kind_without_girders(section):
    with pytest.raises(ValueError, match="^girder_section must be a BeamSection or a "
                                         "GirderProfile"):
        bridges.slab_girder(**DECK, girder_section=section)


@pytest.mark.parametrize("section", ["x", np.nan, -1.0])
def test_slab_girder_names_a_cross_beam_section_of_the_wrong_kind_without_cross_beams(section):
    """Found by the per-argument probe on the final main: accepted and ignored."""
    with pytest.raises(ValueError, match="^cross_beam_section must be a BeamSection"):
        bridges.slab_girder(**DECK, cross_beam_section=section)


@pytest.mark.parametrize("defect", [
    roughness.Bump(x=-1.0, length=0.5, height=0.01),
    roughness.Bump(x=0.1, length=0.5, height=0.01),  # half of it before the start
    roughness.Pothole(x=-0.1, length=0.4, depth=0.01),
    roughness.SettlementRamp(x=2.0, length=6.0, depth=0.02),  # ramp from -4 m
])
def test_a_defect_before_the_road_starts_is_refused(defect):
    road = roughness.Profiles.smooth(12.0, 0.01)
    with pytest.raises(ValueError, match=r"starts at -?[\d.e-]+ m, before the profile's start 0 m"):
        roughness.add_defects(road, [defect])


def test_a_defect_from_the_road_start_on_is_added_whole():
    road = roughness.Profiles.smooth(12.0, 0.01)
    bump = roughness.add_defects(road, [roughness.Bump(x=0.25, length=0.5, height=0.01)])
    assert bump.elevation.max() == pytest.approx(0.01, rel=1e-12)
    ramp = roughness.add_defects(road, [roughness.SettlementRamp(x=6.0, length=6.0,
                                                                 depth=0.02)])
    assert ramp.elevation[0, 0] == pytest.approx(0.0, abs=1e-15)
    assert ramp.elevation.min() == pytest.approx(-0.02, rel=1e-9)


def test_a_csv_that_the_given_delimiter_does_not_split_names_delimiter(tmp_path):
    path = tmp_path / "road.csv"
    np.savetxt(path, np.c_[np.arange(0, 5, 0.5), np.zeros(10)], delimiter=",")
    with pytest.raises(ValueError, match=r"line 2: not a row of numbers split at "
                                         r"delimiter=';'"):
        roughness.read_profile_csv(path, delimiter=";")
    assert roughness.read_profile_csv(path, delimiter=",").x[-1] == pytest.approx(4.5)


@pytest.mark.parametrize("make, match", [
    (lambda: SpeedProfile.constant_acceleration(2.0, -1.1e-308), "^a = -1.1e-308 m/s"),
    (lambda: SpeedProfile.braking(2.0, 5e-324), "^deceleration = 5e-324 m/s"),
    (lambda: SpeedProfile.accelerating(1e-300, 1.0, 2.0, start=1e10), "^v0 = 1e-300 m/s"),
])
def test_a_speed_profile_too_long_for_a_float_names_the_argument(make, match):
    """Found by the property test on a fresh machine: a subnormal rate made a knot at
    t = inf, refused as 'time must hold finite numbers', naming no argument."""
    with pytest.raises(ValueError, match=match):
        make()


def test_a_cruise_below_a_floats_resolution_is_no_cruise():
    assert np.array_equal(SpeedProfile.braking(2.0, 1.0, start=5e-324).time, [0.0, 2.0])
