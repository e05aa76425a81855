"""HIC against closed forms and an independent brute-force search over all sample pairs."""

import math

import numpy as np
import pytest
from scipy.integrate import cumulative_trapezoid
from scipy.optimize import brentq

from enm2d_ros.core.conventions import STANDARD_GRAVITY_MPS2
from enm2d_ros.core.criteria import head_resultant_g, hic, hic_windows
from enm2d_ros.core.errors import InputDataError, ParameterError

X_STAR = brentq(lambda x: np.tan(x) - 5.0 * x / 3.0, 0.5, 1.5)
"""Half-sine optimum: tan x = 5x/3 (x = 1.05279...); the window is 2x/pi * T = 0.670 T."""


def half_sine_hic(peak_g, duration_s):
    """Closed-form HIC of a half-sine whose optimal window fits the window limit."""
    return 2.0 * X_STAR * duration_s / np.pi * (peak_g * np.sin(X_STAR) / X_STAR) ** 2.5


def window_limited_half_sine_hic(peak_g, duration_s, window_s):
    """Closed-form HIC of a half-sine longer than the window: the centred window of W."""
    mean_g = 2.0 * peak_g * duration_s / (np.pi * window_s) * np.sin(
        np.pi * window_s / (2.0 * duration_s))
    return window_s * mean_g ** 2.5


def half_sine_record(peak_g, duration_s, step_s, start_s=0.005, end_s=None):
    n_steps = int(round(((end_s or start_s + duration_s + 0.040)) / step_s))
    t = np.arange(n_steps + 1) * step_s
    phase = (t - start_s) / duration_s
    a = np.where((phase >= 0.0) & (phase <= 1.0), peak_g * np.sin(np.pi * phase), 0.0)
    return t, np.clip(a, 0.0, None)


def brute_force_hic(t, a, window_s, shorten_by_one=False):
    """Search every pair of samples, lag by lag (the reference); optionally off by one.

    ``shorten_by_one`` reproduces the known bug that stops one sample short of the full
    window (a window of n samples searched as n - 1).
    """
    c = np.concatenate(([0.0], np.cumsum(np.diff(t) * (a[1:] + a[:-1]) / 2.0)))
    limit = window_s * (1.0 + 1e-6)
    best = (-1.0, 0, 0)
    max_lag = t.size - 1
    for lag in range(1, max_lag + 1):
        length = t[lag:] - t[:-lag]
        inside = length <= limit
        if not np.any(inside):
            break
        if shorten_by_one and not np.any(t[lag + 1:] - t[:-lag - 1] <= limit):
            break
        value = np.where(inside, length * ((c[lag:] - c[:-lag]) / length) ** 2.5, -1.0)
        i = int(np.argmax(value))
        if value[i] > best[0]:
            best = (float(value[i]), i, i + lag)
    return best


@pytest.mark.parametrize('window_s, duration_s', [
    (0.036, 0.010), (0.036, 0.020), (0.036, 0.037), (0.036, 0.050),
    (0.015, 0.010), (0.015, 0.020),
])
def test_half_sine_matches_closed_form_at_100_khz(window_s, duration_s):
    peak_g = 12.0
    assert 2.0 * X_STAR / np.pi * duration_s <= window_s
    t, a = half_sine_record(peak_g, duration_s, 1e-5)
    result = hic(t, a, window_s)
    expected = half_sine_hic(peak_g, duration_s)
    assert result.value == pytest.approx(expected, rel=1e-4)
    centre_s = 0.005 + duration_s / 2.0
    assert 0.5 * (result.t1_s + result.t2_s) == pytest.approx(centre_s, abs=2e-5)
    assert result.t2_s - result.t1_s == pytest.approx(2.0 * X_STAR / np.pi * duration_s,
                                                      abs=5e-5)


@pytest.mark.parametrize('duration_s', [0.005, 0.0123, 0.030, 0.036])
def test_rectangular_pulse_gives_duration_times_peak_to_the_2_5(duration_s):
    step_s = 1e-4
    t = np.arange(1001) * step_s
    k0 = 100
    k1 = k0 + int(round(duration_s / step_s))
    a = np.zeros_like(t)
    a[k0:k1 + 1] = 20.0
    result = hic(t, a, 0.036)
    true_duration_s = t[k1] - t[k0]
    assert result.value == pytest.approx(true_duration_s * 20.0 ** 2.5, rel=1e-12)
    assert (result.t1_s, result.t2_s) == (t[k0], t[k1])


def test_rectangular_pulse_longer_than_window_is_window_limited():
    t = np.arange(2001) * 1e-4
    a = np.where((t >= 0.01) & (t <= 0.09), 15.0, 0.0)
    h15, h36 = hic_windows(t, a, (0.015, 0.036))
    assert h15.value == pytest.approx(0.015 * 15.0 ** 2.5, rel=1e-9)
    assert h36.value == pytest.approx(0.036 * 15.0 ** 2.5, rel=1e-9)


@pytest.mark.parametrize('window_s, duration_s', [
    (0.036, 0.060), (0.036, 0.080), (0.036, 0.120), (0.015, 0.030), (0.015, 0.050),
])
def test_window_limited_half_sine_needs_the_full_window(window_s, duration_s):
    # Centre and half-window fall on samples, so the centred window W exists exactly. The
    # trapezoid's error on the integral is (pi*step/T)^2/12, 2.5 times that on HIC: < 3e-5.
    peak_g = 10.0
    assert 2.0 * X_STAR / np.pi * duration_s > window_s
    t, a = half_sine_record(peak_g, duration_s, 1e-4)
    expected = window_limited_half_sine_hic(peak_g, duration_s, window_s)
    result = hic(t, a, window_s)
    assert result.value == pytest.approx(expected, rel=5e-5)
    assert result.t2_s - result.t1_s == pytest.approx(window_s, abs=1e-9)
    # The tolerance catches the off-by-one: the shortened search misses the closed form.
    full = brute_force_hic(t, a, window_s)
    shortened = brute_force_hic(t, a, window_s, shorten_by_one=True)
    assert full[0] == pytest.approx(expected, rel=5e-5)
    assert abs(shortened[0] / expected - 1.0) > 5e-4


def test_rectangular_pulse_of_exactly_the_window_exposes_the_off_by_one():
    t = np.arange(1001) * 1e-4
    a = np.where((t >= 0.01 - 1e-9) & (t <= 0.046 + 1e-9), 20.0, 0.0)
    expected = 0.036 * 20.0 ** 2.5
    assert hic(t, a, 0.036).value == pytest.approx(expected, rel=1e-9)
    assert brute_force_hic(t, a, 0.036)[0] == pytest.approx(expected, rel=1e-9)
    assert brute_force_hic(t, a, 0.036, shorten_by_one=True)[0] < expected * (1.0 - 1e-3)


@pytest.mark.parametrize('seed', [0, 1, 2])
def test_kernel_equals_brute_force_on_rough_signals(seed):
    rng = np.random.default_rng(seed)
    t = np.arange(801) * 1e-4
    a = np.abs(np.convolve(rng.normal(size=t.size), np.ones(7) / 7.0, mode='same')) * 30.0
    for window_s in (0.015, 0.036):
        value, i, j = brute_force_hic(t, a, window_s)
        result = hic(t, a, window_s)
        assert result.value == pytest.approx(value, rel=1e-12)
        assert (result.t1_s, result.t2_s) == (t[i], t[j])


def _unbounded(t, a, windows_s):
    """Search with the same kernel without the peak bound or floors: every window."""
    from scipy.integrate import cumulative_trapezoid

    from enm2d_ros.core.criteria.hic import HicScanner, _scan_windows
    scanner = HicScanner(windows_s)
    _scan_windows(t, cumulative_trapezoid(a, t, initial=0.0), 1, t.size, scanner._limits_s,
                  scanner._best_value, scanner._best_i, scanner._best_j, t, 0.0, False,
                  np.full(len(windows_s), -1.0))
    return scanner.results(t)


@pytest.mark.parametrize('record', ['whiplash', 'rough', 'zeros', 'late_peak', 'flat',
                                    'plateau', 'spike', 'non_uniform'])
def test_peak_bound_skips_nothing_that_could_win(record):
    """The offline search skips ends bounded below the best or its floor: same windows."""
    rng = np.random.default_rng(11)
    t = np.arange(3001) * 1e-4
    if record == 'non_uniform':   # steps of 0.05-0.15 ms: the bounds work in time, not samples
        t = np.concatenate(([0.0], np.cumsum(rng.uniform(0.5e-4, 1.5e-4, size=3000))))
    if record == 'whiplash':      # a peak, a rebound, a slow tail (the shape the bound exploits)
        a = (6.0 * np.exp(-((t - 0.07) / 0.012) ** 2) + 2.5 * np.exp(-((t - 0.14) / 0.02) ** 2)
             + 0.3 * np.abs(np.sin(40 * t)))
    elif record == 'rough':
        a = np.abs(np.convolve(rng.normal(size=t.size), np.ones(5) / 5.0, mode='same')) * 20.0
    elif record == 'zeros':       # HIC 0: the first window wins; nothing may replace it
        a = np.zeros_like(t)
    elif record == 'late_peak':
        a = 0.2 + 9.0 * np.exp(-((t - 0.27) / 0.005) ** 2)
    elif record == 'plateau':     # a low, slightly rough plateau: the mean is near the peak
        a = 2.0 + 3.0 * np.exp(-((t - 0.05) / 0.03) ** 2) + 0.05 * rng.random(t.size)
    elif record == 'spike':       # one sample far above the rest: HIC15 shorter than its window
        a = np.full_like(t, 0.5)
        a[1200] = 400.0
    elif record == 'non_uniform':
        a = 4.0 * np.exp(-((t - 0.1) / 0.02) ** 2) + 0.1
    else:
        a = np.full_like(t, 3.0)      # every window of full length ties: the first one wins
    bounded = hic_windows(t, a, (0.015, 0.036))
    assert bounded == _unbounded(t, a, (0.015, 0.036))


def _plain_search(t, a, windows_s):
    """Every window, in the kernel's order and arithmetic, in plain Python: no screen at all.

    Ends j ascending, starts i descending, a window replacing the best of each length only
    when strictly larger; value = L * m * m * sqrt(m) with m = (C_j - C_i) / L.
    """
    c = cumulative_trapezoid(a, t, initial=0.0)
    limits = [w * (1.0 + 1e-6) for w in windows_s]
    best = [(-1.0, 0, 0) for _ in windows_s]
    for j in range(1, t.size):
        for i in range(j - 1, -1, -1):
            length = float(t[j] - t[i])
            if length > max(limits):
                break
            mean = float(c[j] - c[i]) / length
            value = length * mean * mean * math.sqrt(mean)
            for k, limit in enumerate(limits):
                if length <= limit and value > best[k][0]:
                    best[k] = (value, i, j)
    return [(value, float(t[i]), float(t[j])) for value, i, j in best]


@pytest.mark.parametrize('record', ['peak', 'flat', 'zeros', 'spike', 'plateau',
                                    'non_uniform'])
def test_pruned_search_equals_a_plain_search_of_every_window(record):
    """Floors, end bound and block screen against no pruning at all: values and windows."""
    rng = np.random.default_rng(5)
    t = np.arange(501) * 1e-4
    if record == 'non_uniform':
        t = np.concatenate(([0.0], np.cumsum(rng.uniform(0.5e-4, 1.5e-4, size=500))))
    a = {
        'peak': lambda: 8.0 * np.exp(-((t - 0.02) / 0.004) ** 2) + 0.3,
        'flat': lambda: np.full_like(t, 3.0),          # ties: the first window in scan order
        'zeros': lambda: np.zeros_like(t),
        'spike': lambda: np.where(np.arange(t.size) == 240, 300.0, 0.5),
        'plateau': lambda: 2.0 + 0.05 * rng.random(t.size),
        'non_uniform': lambda: 4.0 * np.exp(-((t - 0.025) / 0.006) ** 2) + 0.1,
    }[record]()
    pruned = hic_windows(t, a, (0.015, 0.036))
    assert [(r.value, r.t1_s, r.t2_s) for r in pruned] == _plain_search(t, a, (0.015, 0.036))


def test_non_uniform_sampling_is_searched_exactly():
    rng = np.random.default_rng(7)
    steps = rng.uniform(0.3e-4, 1.7e-4, size=500)
    t = np.concatenate(([0.0], np.cumsum(steps)))
    a = 8.0 + 6.0 * np.sin(2 * np.pi * t / 0.03) ** 2
    for window_s in (0.015, 0.036):
        c = np.concatenate(([0.0], np.cumsum(np.diff(t) * (a[1:] + a[:-1]) / 2.0)))
        length = t[None, :] - t[:, None]
        with np.errstate(divide='ignore', invalid='ignore'):
            value = length * ((c[None, :] - c[:, None]) / length) ** 2.5
        value[~((length > 0) & (length <= window_s * (1 + 1e-6)))] = -1.0
        i, j = np.unravel_index(np.argmax(value), value.shape)
        result = hic(t, a, window_s)
        assert result.value == pytest.approx(value[i, j], rel=1e-12)
        assert result.t2_s - result.t1_s <= window_s * (1 + 1e-6)


def test_hic15_and_hic36_in_one_pass_equal_separate_searches():
    t, a = half_sine_record(15.0, 0.040, 1e-4)
    together = hic_windows(t, a, (0.036, 0.015))
    assert together[0] == hic(t, a, 0.036)
    assert together[1] == hic(t, a, 0.015)


def test_hic_scales_with_unit_as_the_2_5_power():
    t, a = half_sine_record(12.0, 0.037, 1e-4)
    in_g = hic(t, a, 0.036)
    in_mps2 = hic(t, a * STANDARD_GRAVITY_MPS2, 0.036)
    assert in_mps2.value == pytest.approx(in_g.value * STANDARD_GRAVITY_MPS2 ** 2.5, rel=1e-12)
    assert (in_mps2.t1_s, in_mps2.t2_s) == (in_g.t1_s, in_g.t2_s)


def test_head_resultant_is_in_g():
    g = head_resultant_g(np.array([3.0, 0.0]) * STANDARD_GRAVITY_MPS2,
                         np.array([4.0, -2.0]) * STANDARD_GRAVITY_MPS2)
    np.testing.assert_allclose(g, [5.0, 2.0], rtol=1e-15)


def test_record_shorter_than_window_is_rejected():
    t = np.arange(201) * 1e-4
    with pytest.raises(InputDataError, match='too short for the 36 ms HIC window'):
        hic(t, np.ones_like(t), 0.036)


def test_negative_acceleration_is_rejected():
    t = np.arange(501) * 1e-4
    a = np.ones_like(t)
    a[42] = -0.5
    with pytest.raises(InputDataError, match=r'sample 42 \(t = 0.0042 s\)'):
        hic(t, a, 0.036)


@pytest.mark.parametrize('window_s', [0.0, -0.01, np.inf])
def test_bad_window_is_rejected(window_s):
    t = np.arange(501) * 1e-4
    with pytest.raises(ParameterError, match='HIC window'):
        hic(t, np.ones_like(t), window_s)
