"""shaketraj.spectrum against pyrotd, an independent implementation (in the frequency
domain), on a finely sampled synthetic record."""

from __future__ import annotations

import numpy as np
import pyrotd
import pytest

import shaketraj


def synthetic_record(dt: float, seconds: float, pad: float, seed: int = 7) -> np.ndarray:
    """Band-limited noise (0.2-15 Hz) under a rise-and-decay envelope [m/s^2], with `pad`
    seconds of zeros after it (the FFT method then sees no wrap-around)."""
    rng = np.random.default_rng(seed)
    n = int(round(seconds / dt))
    spectrum = np.fft.rfft(rng.standard_normal(n))
    f = np.fft.rfftfreq(n, dt)
    spectrum[(f < 0.2) | (f > 15.0)] = 0.0
    noise = np.fft.irfft(spectrum, n)
    t = np.arange(n) * dt
    envelope = (t / 2.0) ** 2 * np.exp(2.0 * (1.0 - t / 2.0))
    a = 3.0 * envelope * noise / np.std(noise)
    return np.concatenate([a, np.zeros(int(round(pad / dt)))])


@pytest.mark.parametrize("damping", [0.02, 0.05])
def test_spectrum_agrees_with_pyrotd_within_one_percent(damping: float) -> None:
    dt = 0.005
    periods = np.geomspace(0.1, 3.0, 25)
    # zeros for ten decay times 2 zeta pi / T of the longest oscillator after the motion
    a = synthetic_record(dt, 20.0, 10 * periods[-1] / (2 * np.pi * damping))
    ours = shaketraj.spectrum(dt, a, periods, damping=damping)
    theirs = pyrotd.calc_spec_accels(dt, a, 1.0 / periods, osc_damping=damping)["spec_accel"]
    np.testing.assert_array_equal(ours.period, periods)
    np.testing.assert_allclose(ours.psa, theirs, rtol=0.01)
    omega = 2 * np.pi / periods
    np.testing.assert_allclose(ours.psv, ours.psa / omega, rtol=1e-12)
    np.testing.assert_allclose(ours.sd, ours.psa / omega**2, rtol=1e-12)


def test_sample_times_and_the_step_give_one_spectrum() -> None:
    dt = 0.005
    a = synthetic_record(dt, 5.0, 5.0)
    t = 3.0 + dt * np.arange(a.size)
    periods = [0.2, 1.0]
    by_times = shaketraj.spectrum(t, a, periods)
    by_step = shaketraj.spectrum(dt, a, periods)
    np.testing.assert_allclose(by_times.psa, by_step.psa, rtol=1e-9)
    assert isinstance(by_times, shaketraj.Spectrum) and by_times.psa.dtype == np.float64
