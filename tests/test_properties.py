"""Property tests (hypothesis): random finite inputs in the documented ranges never give NaN,
a negative variance, or a result that depends on the batch (issue #15).

Ranges: PSD ``a`` 1e-8..1e-4 m^3/cycle, ``b`` 0.5..3.5, ``0 < f_min < f_max``; beams of
10-20 m with f1 2-10 Hz; oscillators of 0.5-20 Hz with damping ratios 0-0.5; speeds
5-15 m/s. Examples are few (the solver is the slow part) and have no deadline.

The second half (issue 28) calls the public builders, damping laws, PSDs, smooth profiles
and the double log-normal fit with valid arguments, one of them possibly corrupted: what is
accepted gives finite results, what is refused names the argument. 150 examples each (about
half a second; ``BVI_NB_INPUT_EXAMPLES`` sets another number, e.g. 2000 for a long search).
The same for this round's ``Output``, ``bridges.Support``, ``codes.dynamic_allowance``,
``iri.iri_from_elevation``, the ``SpeedProfile`` constructors and the drive-by spectrum and
frequency identification, 60 examples each (all pass at 2000).
"""

import os
import re
from decimal import Decimal, localcontext

import numpy as np
import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st
from scipy.integrate import quad

from bvi_nb import bridges, fitting, montecarlo, paper, roughness
from bvi_nb.simulate import crossing
from bvi_nb.vehicles import Oscillator

# The same examples on every run (a test suite must not pass or fail by chance: CI once
# drew a subnormal deceleration that no earlier run had). BVI_NB_HYPOTHESIS_RANDOM=1 explores
# new ones, with BVI_NB_INPUT_EXAMPLES=1000 or so, when a change touches the checks.
DERANDOMIZE = not os.environ.get("BVI_NB_HYPOTHESIS_RANDOM")
FEW = settings(max_examples=6, deadline=None, database=None, derandomize=DERANDOMIZE,
               suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
SOME = settings(max_examples=30, deadline=None, database=None, derandomize=DERANDOMIZE)

coefficient = st.floats(1e-8, 1e-4)
exponent = st.floats(0.5, 3.5)


@st.composite
def psds(draw, f_max_range=(0.3, 5.0)):
    f_max = draw(st.floats(*f_max_range))
    f_min = draw(st.floats(0.05, 0.5)) * f_max
    return roughness.HondaPSD(a=draw(coefficient), b=draw(exponent), f_min=f_min, f_max=f_max)


@st.composite
def beams(draw):
    length = draw(st.floats(10.0, 20.0))
    f1 = draw(st.floats(2.0, 10.0))
    mu = 1e4
    ei = (2 * length**2 * f1 / np.pi) ** 2 * mu
    return bridges.beam(length, ei, mu, 6, damping_ratio=draw(st.floats(0.0, 0.1)))


@st.composite
def oscillators(draw):
    mass = draw(st.floats(1e3, 1e5))
    omega = 2 * np.pi * draw(st.floats(0.5, 20.0))
    ratio = draw(st.floats(0.0, 0.5))
    return Oscillator(mass=mass, damping=2 * ratio * mass * omega, stiffness=mass * omega**2)


@SOME
@given(psds())
def test_psd_variance_is_positive_finite_and_the_integral_of_g(psd):
    variance = psd.variance()
    assert np.isfinite(variance) and variance > 0
    reference, _ = quad(lambda f: float(psd(f)), psd.f_min, psd.f_max, limit=200,
                        epsabs=0, epsrel=1e-10)
    assert variance == pytest.approx(reference, rel=1e-4)


@SOME
@given(psds(), st.floats(1.0, 30.0), st.integers(1, 3), st.integers(0, 2**32 - 1),
       st.integers(0, 5))
def test_profiles_are_finite_and_independent_of_the_batch(psd, length, n, seed, start):
    dx = 0.5 / psd.f_max
    batch = roughness.sample(psd, length=length, dx=dx, n_samples=n + 1, seed=seed,
                             start=start)
    assert np.all(np.isfinite(batch.elevation)) and np.all(np.isfinite(batch.slope))
    alone = roughness.sample(psd, length=length, dx=dx, n_samples=1, seed=seed,
                             start=start + n)
    np.testing.assert_array_equal(batch.elevation[n], alone.elevation[0])
    np.testing.assert_array_equal(batch.slope[n], alone.slope[0])


@FEW
@given(beams(), oscillators(), psds(f_max_range=(0.5, 1.5)), st.floats(5.0, 15.0),
       st.integers(0, 2**32 - 1))
def test_crossings_are_finite_and_independent_of_the_batch(beam, vehicle, psd, speed, seed):
    profiles = roughness.sample(psd, length=beam.length, dx=0.25, n_samples=3, seed=seed)
    batch = crossing(beam, vehicle, speed=speed, profile=profiles, n_modes=3)
    for name in ("displacement", "contact_force", "vehicle_displacement",
                 "vehicle_acceleration"):
        assert np.all(np.isfinite(getattr(batch, name))), name
    assert np.all(np.isfinite(batch.daf())) and np.all(batch.daf() > 0)
    alone = crossing(beam, vehicle, speed=speed, profile=profiles[2], n_modes=3,
                     dt=batch.dt)
    np.testing.assert_array_equal(batch.displacement[2], alone.displacement[0])
    np.testing.assert_array_equal(batch.contact_force[2], alone.contact_force[0])


@FEW
@given(beams(), oscillators(), psds(f_max_range=(0.5, 1.5)), st.integers(2, 5),
       st.integers(1, 3), st.integers(0, 2**32 - 1))
def test_monte_carlo_statistics_are_finite_and_independent_of_the_chunks(
        beam, vehicle, psd, n_samples, chunk, seed):
    options = dict(n_samples=n_samples, seed=seed, speed=10.0, n_modes=3, progress=False,
                   dx=0.25)
    one = montecarlo.run(beam, vehicle, psd, chunk_size=1, **options)
    other = montecarlo.run(beam, vehicle, psd, chunk_size=chunk, **options)
    assert np.all(np.isfinite(one.mean)) and np.all(np.isfinite(one.std))
    assert np.all(one.std >= 0) and np.all(np.isfinite(one.daf))
    for name in ("daf", "mean", "std"):
        np.testing.assert_array_equal(getattr(one, name), getattr(other, name))


@SOME
@given(st.integers(2, 40), st.floats(-1e8, 1e8), st.floats(1e-12, 1e3),
       st.integers(0, 2**32 - 1))
def test_running_variance_is_never_negative(n, offset, scale, seed):
    histories = offset + scale * np.random.default_rng(seed).standard_normal((n, 7, 2))
    acc = montecarlo.Welford((7, 2))
    acc.add(histories)
    std = acc.std()
    assert np.all(np.isfinite(std)) and np.all(std >= 0)
    # Welford's rounding error grows with |offset| / scale (cancellation)
    np.testing.assert_allclose(std, histories.std(axis=0, ddof=1), rtol=1e-6,
                               atol=1e-12 * (abs(offset) + scale))


@SOME
@given(st.integers(10, 200), st.floats(0.0, 1.5), st.floats(0.01, 0.5), st.floats(0.0, 1.0),
       st.floats(0.01, 0.5), st.floats(0.05, 0.95), st.integers(0, 2**32 - 1))
def test_double_lognormal_fits_are_never_nan(n, mu1, s1, shift, s2, w, seed):
    rng = np.random.default_rng(seed)
    first = rng.random(n) < w
    y = np.where(first, rng.normal(mu1, s1, n), rng.normal(mu1 + shift, s2, n))
    fit = fitting.fit_double_lognormal(np.exp(y))
    for value in (fit.weight, fit.mu, fit.sigma, fit.loglik, fit.aic, fit.ks):
        assert np.all(np.isfinite(value))
    assert np.all(fit.sigma > 0) and fit.weight.sum() == pytest.approx(1.0)
    assert np.isfinite(fit.mean()) and fit.var() >= 0


# --------------------------------------------------------------------------------------------
# Inputs checked at the door (issue 28): the public builders, damping laws, PSDs, smooth
# profiles and the fit. Each example draws valid arguments and corrupts at most one of them
# with a value of the wrong type, NaN, an infinity or the wrong sign/shape. An accepted call
# gives finite results (and the closed forms where there are some); a refused one raises
# ValueError or TypeError whose message names the corrupted argument, or, when none was
# corrupted, one of the documented reasons (Rayleigh's sign bound, a mode the mesh lacks,
# a PSD double precision cannot hold).

INPUTS = settings(max_examples=int(os.environ.get("BVI_NB_INPUT_EXAMPLES", 150)), deadline=None,
                  database=None, derandomize=DERANDOMIZE,
                  suppress_health_check=[HealthCheck.too_slow])
BAD = st.sampled_from([None, "1", np.nan, np.inf, -np.inf, -1.0, 0.0, True, [1.0, 2.0], 1j,
                       {}])


@st.composite
def _arguments(draw, valid, bad=None):
    """``(kwargs, corrupted name or None)``: valid draws with at most one argument replaced
    by a bad value (``bad[name]`` if given, else :data:`BAD`)."""
    kwargs = {name: draw(strategy) for name, strategy in valid.items()}
    corrupt = draw(st.one_of(st.none(), st.sampled_from(sorted(valid))))
    if corrupt is not None:
        kwargs[corrupt] = draw((bad or {}).get(corrupt, BAD))
    return kwargs, corrupt


def _call(function, kwargs, corrupt, labels=None, reasons=()):
    """``function(**kwargs)``, or None after checking that a refusal names the corrupted
    argument (its label in the message, ``labels.get(name, name)``) or, with no corruption,
    one of ``reasons``."""
    try:
        out = function(**kwargs)
    except (ValueError, TypeError) as err:
        event(f"refused ({'corrupted' if corrupt else 'valid draw'})")
        message = str(err)
        if corrupt is not None:
            label = (labels or {}).get(corrupt, corrupt)
            assert re.search(rf"(?<![\w.]){re.escape(label)}(?![\w])", message), (corrupt, message)
        else:
            assert any(reason in message for reason in reasons), (kwargs, message)
        return None
    event(f"accepted ({'corrupted' if corrupt else 'valid draw'})")
    return out


def _finite_bridge(bridge):
    n = min(3, bridge.n_dof)
    assert np.all(np.isfinite(bridge.frequencies(n))) and np.all(bridge.frequencies(n) > 0)
    assert np.all(np.isfinite(bridge.damping_ratios(n)))
    assert np.all(np.isfinite(bridge.node_xy(bridge.n_nodes)))


@INPUTS
@given(_arguments(dict(length=st.floats(1.0, 100.0), EI=st.floats(1e6, 1e12),
                       mass_per_length=st.floats(1e2, 1e5), n_elements=st.integers(1, 12),
                       damping_ratio=st.floats(0.0, 0.2)),
                  dict(n_elements=st.sampled_from([0, 2.5, None, "4", True, -3]),
                       damping_ratio=st.sampled_from([None, "0.02", np.nan, 1.0, -0.1, True]))))
def test_beam_builder_accepts_or_names_the_argument(arguments):
    kwargs, corrupt = arguments
    bridge = _call(bridges.beam, kwargs, corrupt)
    if bridge is not None:
        _finite_bridge(bridge)
        # Rayleigh at modes 1 and 2 with equal ratios gives them back
        xi = bridge.damping_ratios(2)
        np.testing.assert_allclose(xi, kwargs["damping_ratio"], rtol=1e-9, atol=1e-15)


DAMPING_BAD = dict(
    damping_ratios=st.sampled_from([(0.02,), 0.02, None, "ab", (0.02, None), (0.02, 1.5),
                                    (-0.1, 0.02), [[0.02, 0.02]]]),
    damping_modes=st.sampled_from([(1,), (1, 1), (0, 2), (1, 2.5), "12", None, (1, 10**6)]),
    supports=st.sampled_from(["sides", None, 1]),
    n_x=st.sampled_from([0, 2.5, None, "4"]), n_y=st.sampled_from([0, -1, None, 1.5]),
    poisson_ratio=st.sampled_from([0.5, -1.0, "x", None, np.nan]))
DAMPING_REASONS = ("damping_ratios", "damping_modes", "no free degree of freedom")


def _damping(largest=0.1):
    """Two ratios within 10 % of each other (mostly inside Rayleigh's sign bound) at two
    different modes 1..4."""
    ratios = st.tuples(st.floats(0.0, largest), st.floats(0.9, 1.1)).map(
        lambda r: (r[0], r[0] * r[1]))
    return dict(damping_ratios=ratios,
                damping_modes=st.lists(st.integers(1, 4), min_size=2, max_size=2,
                                       unique=True).map(tuple))


@INPUTS
@given(_arguments(dict(length=st.floats(1.0, 50.0), width=st.floats(1.0, 20.0),
                       n_x=st.integers(1, 4), n_y=st.integers(1, 4),
                       thickness=st.floats(0.05, 1.0), youngs_modulus=st.floats(1e9, 1e11),
                       poisson_ratio=st.floats(-0.9, 0.49), density=st.floats(500.0, 8000.0),
                       supports=st.sampled_from(["all", "ends"]), **_damping()),
                  DAMPING_BAD))
def test_plate_builder_accepts_or_names_the_argument(arguments):
    kwargs, corrupt = arguments
    bridge = _call(bridges.plate, kwargs, corrupt, reasons=DAMPING_REASONS)
    if bridge is not None:
        _finite_bridge(bridge)


RIGIDITY_BAD = st.sampled_from([-np.eye(3), np.diag([1e7, 1e7, -1.0]), np.eye(2), "stiff",
                                np.full((3, 3), np.nan),
                                np.array([[1e7, 1e6, 0], [0, 1e7, 0], [0, 0, 1e6]])])


@INPUTS
@given(_arguments(dict(length=st.floats(5.0, 40.0), width=st.floats(2.0, 12.0),
                       n_x=st.integers(2, 4), n_y=st.integers(2, 4),
                       slab_thickness=st.floats(0.1, 0.4), youngs_modulus=st.floats(1e10, 5e10),
                       poisson_ratio=st.floats(0.0, 0.3), density=st.floats(2000.0, 2600.0),
                       girder_lines=st.sets(st.integers(1, 3), max_size=2).map(tuple),
                       rigidity=st.one_of(st.none(), st.floats(1e6, 1e8).map(
                           lambda d: np.diag([d, 0.5 * d, 0.3 * d]))),
                       **_damping(0.05)),
                  DAMPING_BAD | dict(girder_lines=st.sampled_from(
                      [2, "23", (0,), (99,), (2, 2), (2.5,), None]), rigidity=RIGIDITY_BAD)))
def test_slab_girder_builder_accepts_or_names_the_argument(arguments):
    kwargs, corrupt = arguments
    kwargs["girder_section"] = paper.GIRDER
    bridge = _call(bridges.slab_girder, kwargs, corrupt, reasons=DAMPING_REASONS)
    if bridge is not None:
        _finite_bridge(bridge)


@INPUTS
@given(_arguments(dict(f1=st.floats(0.1, 100.0), f2=st.one_of(st.floats(1.01, 100.0),
                                                               st.just(np.inf)),
                       xi1=st.floats(0.0, 0.5), xi2=st.floats(0.0, 0.5))))
def test_rayleigh_ratios_accepts_or_names_the_argument(arguments):
    kwargs, corrupt = arguments
    if corrupt != "f2" and isinstance(kwargs["f1"], float) and np.isfinite(kwargs["f2"]):
        kwargs["f2"] = kwargs["f2"] * kwargs["f1"]  # f2 given as a multiple of f1
    law = _call(bridges.rayleigh_ratios, kwargs, corrupt, reasons=("xi2/xi1",))
    if law is not None:
        f1, f2 = kwargs["f1"], kwargs["f2"]
        f = np.geomspace(0.1 * f1, 10 * (f2 if np.isfinite(f2) else f1), 9)
        assert np.all(np.isfinite(law(f))) and np.all(law(f) >= 0)
        assert law(f1) == pytest.approx(kwargs["xi1"], rel=1e-9, abs=1e-15)
        if np.isfinite(f2):
            assert law(f2) == pytest.approx(kwargs["xi2"], rel=1e-9, abs=1e-15)


@INPUTS
@given(_arguments(dict(ratio=st.floats(0.0, 0.9), frequency_hz=st.floats(0.01, 1e3))),
       st.sampled_from(["mass", "stiffness"]))
def test_one_coefficient_laws_accept_or_name_the_argument(arguments, kind):
    kwargs, corrupt = arguments
    make = bridges.mass_proportional if kind == "mass" else bridges.stiffness_proportional
    law = _call(make, kwargs, corrupt)
    if law is not None:
        assert law(kwargs["frequency_hz"]) == pytest.approx(kwargs["ratio"], rel=1e-12,
                                                            abs=1e-15)


def _log_uniform(low, high):
    return st.floats(np.log10(low), np.log10(high)).map(lambda e: float(10.0**e))


def _band():
    """(f_min, f_max) from 1e-30 to 1e30 cycle/m, from one ulp-wide to 30 decades wide."""
    return st.tuples(_log_uniform(1e-30, 1e3), st.one_of(
        _log_uniform(1e-14, 1.0).map(lambda w: 1.0 + w), _log_uniform(2.0, 1e27)))


def _exact_power_law_variance(coef, exponent, f_min, f_max):
    with localcontext() as ctx:
        ctx.prec = 60
        c, e, a, b = (v if isinstance(v, Decimal) else Decimal(float(v))
                      for v in (coef, exponent, f_min, f_max))
        p = 1 - e
        return float(c * (b.ln() - a.ln()) if p == 0 else c * (b**p - a**p) / p)


PSD_REASONS = ("beyond", "overflows")


@INPUTS
@given(_arguments(dict(a=_log_uniform(1e-300, 1e300), b=st.one_of(
    st.floats(0.1, 50.0), _log_uniform(1e-14, 1e-3).map(lambda d: 1.0 + d)), band=_band())))
def test_honda_psd_accepts_or_names_the_parameter(arguments):
    kwargs, corrupt = arguments
    band = kwargs.pop("band")
    if corrupt == "band":
        kwargs["f_min"], corrupt = band, "f_min"
    else:
        kwargs["f_min"], kwargs["f_max"] = band[0], band[0] * band[1]
    psd = _call(roughness.HondaPSD, kwargs, corrupt, reasons=PSD_REASONS,
                labels=dict(a="roughness coefficient a", b="exponent b"))
    if psd is not None:
        exact = _exact_power_law_variance(psd.a, psd.b, psd.f_min, psd.f_max)
        # observed: at most 2.2e-13 over 20000 random draws (the logarithmic form near 1e300)
        assert psd.variance() == pytest.approx(exact, rel=7e-13)
        assert np.all(np.isfinite(psd(np.geomspace(psd.f_min, psd.f_max, 5))))


@INPUTS
@given(_arguments(dict(gd0=_log_uniform(1e-300, 1e300), waviness=st.floats(0.1, 30.0),
                       n0=_log_uniform(1e-3, 1e3), band=_band())))
def test_iso_psd_accepts_or_names_the_parameter(arguments):
    kwargs, corrupt = arguments
    band = kwargs.pop("band")
    if corrupt == "band":
        kwargs["f_max"], corrupt = band, "f_max"
    else:
        kwargs["f_min"], kwargs["f_max"] = band[0], band[0] * band[1]
    psd = _call(roughness.ISO8608PSD, kwargs, corrupt, reasons=PSD_REASONS)
    if psd is not None:
        with localcontext() as ctx:
            ctx.prec = 60
            coef = Decimal(psd.gd0) * Decimal(psd.n0) ** Decimal(psd.waviness)
        exact = _exact_power_law_variance(coef, psd.waviness, psd.f_min, psd.f_max)
        assert psd.variance() == pytest.approx(exact, rel=7e-13)  # observed: at most 2.2e-13
        assert np.all(np.isfinite(psd(np.geomspace(psd.f_min, psd.f_max, 5))))


@INPUTS
@given(_arguments(dict(length=_log_uniform(1e-3, 1e4), dx=_log_uniform(1e-3, 10.0))))
def test_smooth_profile_accepts_or_names_the_argument(arguments):
    kwargs, corrupt = arguments
    profile = _call(roughness.Profiles.smooth, kwargs, corrupt)
    if profile is not None:
        x = profile.x
        assert np.all(np.isfinite(x)) and x[0] == 0.0 and x.size >= 2
        assert x[-1] >= kwargs["length"] * (1 - 1e-12)
        assert not np.any(profile.elevation) and not np.any(profile.slope)


@st.composite
def _dafs(draw):
    """DAF samples: a log-normal mixture, or values a few ulps apart (not all equal)."""
    n = draw(st.integers(10, 60))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    if draw(st.booleans()):
        y = np.where(rng.random(n) < 0.5, rng.normal(0.1, 0.05, n), rng.normal(0.3, 0.1, n))
        return np.exp(y)
    x0 = draw(_log_uniform(1e-3, 1e3))
    steps = rng.integers(0, 4, n)
    steps[0], steps[1] = 0, 1
    return x0 * (1.0 + steps * np.finfo(float).eps)


SAMPLES_BAD = st.sampled_from(["abc", None, [1.1] * 5, [1.1] * 9 + [np.nan], [1.1] * 9 + [-1.0],
                               np.ones((4, 5)), [1.3] * 12, [1.1] * 9 + ["x"]])


@INPUTS
@given(_arguments(dict(samples=_dafs(), n_starts=st.integers(1, 8), tol=_log_uniform(1e-10, 1e-4),
                       max_iter=st.integers(1, 300)),
                  dict(samples=SAMPLES_BAD,
                       n_starts=st.sampled_from([0, 10**7, 2.5, None, "5"]),
                       max_iter=st.sampled_from([0, 2.5, None]))))
def test_double_lognormal_fit_accepts_or_names_the_argument(arguments):
    kwargs, corrupt = arguments
    fit = _call(fitting.fit_double_lognormal, kwargs, corrupt)
    if fit is not None:
        for value in (fit.weight, fit.mu, fit.sigma, fit.loglik, fit.aic, fit.ks):
            assert np.all(np.isfinite(value))
        assert np.all(fit.sigma > 0) and fit.weight.sum() == pytest.approx(1.0)
        x = np.asarray(kwargs["samples"])
        assert x.min() * (1 - 1e-9) <= fit.ppf(0.5) <= x.max() * (1 + 1e-9)


# --------------------------------------------------------------------------------------------
# The same for this round's public functions (issue 28, audit): Output, Support, the codes'
# dynamic allowance, the IRI of plain arrays, the speed profiles and the drive-by spectra.
# Fewer examples (each call is cheap, but there are more tests): ``BVI_NB_INPUT_EXAMPLES``
# still sets the number.

ROUND = settings(max_examples=int(os.environ.get("BVI_NB_INPUT_EXAMPLES", 60)), deadline=None,
                 database=None, derandomize=DERANDOMIZE,
                 suppress_health_check=[HealthCheck.too_slow])
#: A location argument left out (None) is refused by the list of locations the quantity
#: takes ("needs exactly one location: node= or point= or x="), which names it too.
OUTPUT_FORMS = {
    "displacement": dict(node=st.integers(1, 200)),
    "velocity": dict(point=st.tuples(st.floats(0.0, 50.0), st.floats(0.0, 10.0))),
    "moment": dict(x=st.floats(0.0, 50.0)),
    "reaction": dict(support=st.integers(0, 5)),
}


@ROUND
@given(st.data(), st.sampled_from(sorted(OUTPUT_FORMS)))
def test_output_accepts_or_names_the_argument(data, quantity):
    from bvi_nb.outputs import Output

    kwargs, corrupt = data.draw(_arguments(
        dict(quantity=st.just(quantity), **OUTPUT_FORMS[quantity]),
        dict(quantity=st.sampled_from([None, "moments", 3, "", True]))))
    output = _call(Output, kwargs, corrupt)
    if output is not None:
        assert isinstance(output.label(), str) and output.label()
        for name in ("node", "support", "x", "point"):
            value = getattr(output, name)
            if value is not None:
                assert np.all(np.isfinite(value)), (name, value)
        assert Output(**output.to_dict()) == output


@ROUND
@given(_arguments(dict(x=st.floats(0.0, 200.0),
                       stiffness=st.one_of(st.none(), _log_uniform(1e3, 1e12)),
                       rotational_stiffness=st.one_of(st.none(), _log_uniform(1e3, 1e12)))))
def test_support_accepts_or_names_the_argument(arguments):
    kwargs, corrupt = arguments
    support = _call(bridges.Support, kwargs, corrupt)
    if support is not None:
        assert isinstance(support.x, float) and np.isfinite(support.x)
        for name in ("stiffness", "rotational_stiffness"):
            value = getattr(support, name)
            assert value is None or (isinstance(value, float) and 0 < value < np.inf), name
        assert support.hard == (support.stiffness is None)


@ROUND
@given(st.data(), st.sampled_from(["aashto-lrfd", "aashto-standard", "csa-s6", "jtg-d60",
                                   "en1991-2-fatigue"]))
def test_dynamic_allowance_accepts_or_names_the_argument(data, code):
    from bvi_nb import codes

    kwargs, corrupt = data.draw(_arguments(
        dict(code=st.just(code), limit_state=st.sampled_from(codes.CODES[code].limit_states),
             frequency=st.floats(0.1, 50.0), span=st.floats(1.0, 300.0),
             n_axles=st.integers(1, 12), roughness=st.sampled_from(sorted(codes.ROUGHNESS)),
             distance_to_joint=st.one_of(st.none(), st.floats(0.0, 100.0)),
             axles_1_to_3=st.booleans()),
        dict(code=st.sampled_from([None, "bs5400", 3, "", True]),
             limit_state=st.sampled_from([None, "service", 1, "STRENGTH"]),
             n_axles=st.sampled_from([0, 2.5, None, "3", True, -1]),
             roughness=st.sampled_from([None, "poor", 1.2, [1.0, 2.0], {}, True]),
             axles_1_to_3=st.sampled_from([1, 0.0, "yes", None]))))
    if kwargs["axles_1_to_3"] is True and corrupt != "n_axles":
        kwargs["n_axles"] = 3  # axles 1 to 3 are three axles
    allowance = _call(codes.dynamic_allowance, kwargs, corrupt)
    if allowance is not None:
        # the largest allowance of the five codes is 1.4 x 1.3 - 1 = 0.82 (EN fatigue at a
        # joint); none is negative
        assert isinstance(allowance, float) and 0.0 <= allowance < 1.0


@st.composite
def _road(draw):
    """Positions [m] at a uniform spacing over 12-40 m and a rough elevation on them [m]."""
    dx = draw(st.sampled_from([0.05, 0.1, 0.25]))
    n = int(draw(st.floats(12.0, 40.0)) / dx) + 1
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    scale = draw(_log_uniform(1e-5, 1e-1))
    return np.arange(n) * dx, scale * np.cumsum(rng.standard_normal(n)) * np.sqrt(dx)


@ROUND
@given(_road(), st.data())
def test_iri_from_elevation_accepts_or_names_the_argument(road, data):
    from bvi_nb import iri

    x, z = road
    kwargs, corrupt = data.draw(_arguments(
        dict(x=st.just(x), elevation=st.just(z),
             segment=st.one_of(st.none(), st.sampled_from([5.0, 10.0]))),
        dict(x=st.sampled_from([None, "x", 3.0, x[::-1], np.append(x[:-1], np.nan),
                                x[:5], x.reshape(1, -1)]),
             elevation=st.sampled_from([None, "z", z[:-1], np.append(z[:-1], np.inf),
                                        z.astype(complex)]))))
    value = _call(iri.iri_from_elevation, kwargs, corrupt,
                  reasons=("the IRI needs at least",))
    if value is not None:
        assert np.all(np.isfinite(value)) and np.all(np.asarray(value) >= 0)
        if kwargs["segment"] is None:
            # a straight line has no roughness: IRI 0 whatever its grade
            line = iri.iri_from_elevation(x, 0.01 * x)
            assert line == pytest.approx(0.0, abs=1e-9)


SPEED_REASONS = ("final_speed must be", "gives a profile longer than a float can hold")


@ROUND
@given(st.data(), st.sampled_from(["braking", "accelerating", "constant_acceleration",
                                   "from_distance"]))
def test_speed_profile_constructors_accept_or_name_the_argument(data, kind):
    from bvi_nb.simulate import SpeedProfile

    v0 = st.floats(1.0, 40.0)
    valid = {
        "braking": dict(v0=v0, deceleration=st.floats(0.1, 8.0), start=st.floats(0.0, 50.0),
                        final_speed=st.floats(0.0, 0.9)),
        "accelerating": dict(v0=v0, acceleration=st.floats(0.1, 4.0),
                             final_speed=st.floats(1.1, 3.0), start=st.floats(0.0, 50.0)),
        "constant_acceleration": dict(v0=v0, a=st.floats(-8.0, 4.0)),
        "from_distance": dict(x=st.lists(st.floats(1.0, 50.0), min_size=1, max_size=4).map(
            lambda d: np.concatenate([[0.0], np.cumsum(d)])), v=st.just(None),
            after=st.sampled_from(["end", "hold"])),
    }[kind]
    kwargs, corrupt = data.draw(_arguments(valid, dict(after=st.sampled_from(
        [None, "stop", 1, True]))))
    if kind in ("braking", "accelerating") and corrupt not in ("v0", "final_speed"):
        kwargs["final_speed"] *= kwargs["v0"]  # a fraction (braking) or multiple of v0
    if kind == "from_distance" and corrupt != "v":
        speeds = data.draw(st.lists(st.floats(0.5, 40.0), min_size=len(kwargs["x"]),
                                    max_size=len(kwargs["x"])) if np.ndim(kwargs["x"]) == 1
                           and not isinstance(kwargs["x"], str) else st.just([5.0, 6.0]))
        kwargs["v"] = speeds
    profile = _call(getattr(SpeedProfile, kind), kwargs, corrupt, reasons=SPEED_REASONS)
    if profile is not None:
        end = profile.end_time if np.isfinite(profile.end_time) else 10.0
        s, v, a = profile.state(np.linspace(0.0, end, 7))
        assert np.all(np.isfinite(s)) and np.all(np.isfinite(v)) and np.all(np.isfinite(a))
        assert np.all(v >= -1e-12) and np.all(np.diff(s) >= -1e-9)


@st.composite
def _signals(draw):
    """A vehicle signal: a sine of 1-20 Hz in noise, 1-3 passes of 4-20 s at 50-400 Hz."""
    from bvi_nb.simulate import VehicleSignal

    fs = draw(st.sampled_from([50.0, 100.0, 200.0, 400.0]))
    n = int(draw(st.floats(4.0, 20.0)) * fs)
    t = np.arange(n) / fs
    f0 = draw(st.floats(1.0, min(20.0, 0.4 * fs)))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    values = np.sin(2 * np.pi * f0 * t) + 0.1 * rng.standard_normal((draw(st.integers(1, 3)), n))
    return VehicleSignal(t=t, x=10.0 * t, values=values, sampling_rate=fs,
                         quantity="vehicle acceleration", units="m/s^2"), f0


@ROUND
@given(_signals(), st.data())
def test_spectrum_and_identify_frequency_accept_or_name_the_argument(signal, data):
    from bvi_nb import driveby

    sig, f0 = signal
    kwargs, corrupt = data.draw(_arguments(
        dict(sig=st.just(sig), resolution_hz=st.one_of(st.none(), st.floats(0.3, 2.0)),
             window=st.sampled_from(["hann", "hamming", "boxcar", "blackman"]),
             band=st.one_of(st.none(), st.just((0.5 * f0, 1.5 * f0))),
             pad=st.integers(1, 16)),
        dict(window=st.sampled_from([None, "nonsense", 3, ("tukey", 0.5), True]),
             band=st.sampled_from(["ab", (2.0,), (3.0, 1.0), (-1.0, 2.0), (1.0, np.nan),
                                   (1.0, 2.0, 3.0)]),
             pad=st.sampled_from([0, 100, 2.5, None, "8"]))))
    spec = _call(driveby.spectrum, kwargs, corrupt)
    if spec is None:
        return
    assert np.all(np.isfinite(spec.psd)) and np.all(spec.psd >= 0)
    assert spec.psd.shape == (sig.n_passes, spec.f.size) and spec.resolution_hz > 0
    kwargs, corrupt = data.draw(_arguments(
        dict(spec=st.just(spec), band=st.just((0.5 * f0, 1.5 * f0))),
        dict(band=st.sampled_from([None, "ab", (2.0,), (3.0, 1.0), (-1.0, 2.0),
                                   (1.0, np.inf)]))))
    estimate = _call(driveby.identify_frequency, kwargs, corrupt,
                     reasons=("band must be (low, high) [Hz] holding at least 3",))
    if estimate is not None:
        lo, hi = kwargs["band"]
        assert np.all(np.isfinite(estimate.per_pass))
        assert np.all((estimate.per_pass >= lo) & (estimate.per_pass <= hi))
        # the sine's peak, to within the window's resolution (the noise is 20 dB down)
        if kwargs["band"] == (0.5 * f0, 1.5 * f0):
            assert estimate.mean == pytest.approx(f0, abs=spec.resolution_hz)
