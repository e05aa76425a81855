"""Head Injury Criterion: exact search over every pair of samples.

    HIC = max over t1 < t2, t2 - t1 <= W of  (t2 - t1) * [ 1/(t2 - t1) * int_t1^t2 a dt ]^2.5

with a the resultant head-CG acceleration in g (1 g = conventions.STANDARD_GRAVITY_MPS2) and
t in s; W = 15 ms (HIC15) or 36 ms (HIC36).

How it is computed
    The integral is the cumulative trapezoid C of a over the samples (the exact integral of
    the piecewise-linear signal through them), so the window [t_i, t_j] has the mean
    (C_j - C_i) / (t_j - t_i). Every pair of samples i < j with t_j - t_i <= W is tried,
    the full window length included (a window of n samples spans n - 1 steps; stopping one
    sample short is a known bug of some implementations). The window test allows
    W * (1 + validation.WINDOW_RTOL) so that rounding in the time column cannot drop the
    full window.

Sampling
    Non-uniform sampling is handled exactly: windows are bounded by time, not by a sample
    count, and the trapezoid uses the actual steps.

Ties
    Windows are scanned by end sample j ascending and, for each j, start sample i descending;
    a later window replaces the best only if it is strictly larger. The offline and the
    streaming forms share the kernel and so return the same window.

Cost
    O(N * W / step) at worst: one numba loop, all windows of all lengths in one pass. A
    window is evaluated in full (division, square root) only when a multiply-only screen
    says that it may beat the best so far (see ``_SCREEN_FACTOR``), and 16 starts are
    screened at once first (``_BLOCK``); neither skips a winner. The offline search also
    starts from a floor per window length (``_full_window_floors``) and skips every end
    whose windows are bounded below the best or the floor by their peak sample and their
    integral (``_PEAK_BOUND_FACTOR``); that never skips a winner either. The streaming
    search (``scan_last``) uses the screens, not the floors or the end bound.
"""

from dataclasses import dataclass

import numba
import numpy as np
from scipy.integrate import cumulative_trapezoid

from enm2d_ros.core.conventions import STANDARD_GRAVITY_MPS2
from enm2d_ros.core.criteria.validation import (
    WINDOW_RTOL,
    check_channel,
    check_duration,
    check_time_base,
)
from enm2d_ros.core.errors import InputDataError, ParameterError

HIC15_WINDOW_S = 0.015
HIC36_WINDOW_S = 0.036


@dataclass(frozen=True)
class HicResult:
    """The maximum of the HIC expression over all windows up to ``window_s``.

    Attributes
    ----------
    value : float
        HIC (acceleration in g, time in s; dimensionless by convention).
    t1_s, t2_s : float
        Start and end of the maximising window, in s.
    window_s : float
        Longest window searched, in s.
    """

    value: float
    t1_s: float
    t2_s: float
    window_s: float


def head_resultant_g(head_ax_mps2, head_az_mps2):
    """Return the resultant of the planar head-CG acceleration, in g.

    Parameters
    ----------
    head_ax_mps2, head_az_mps2 : array_like
        Head-CG acceleration components, in m/s^2 (any one orthogonal frame of the sagittal
        plane; the model has no y component).

    Returns
    -------
    ndarray
        sqrt(ax^2 + az^2) / STANDARD_GRAVITY_MPS2.
    """
    return np.hypot(head_ax_mps2, head_az_mps2) / STANDARD_GRAVITY_MPS2


def hic(t_s, accel_g, window_s):
    """Compute HIC for one maximum window length.

    Parameters
    ----------
    t_s : array_like
        Sample times, in s (strictly increasing; need not be uniform).
    accel_g : array_like
        Resultant acceleration at the head CG, in g (>= 0).
    window_s : float
        Longest window, in s (0.015 for HIC15, 0.036 for HIC36).

    Returns
    -------
    HicResult
    """
    return hic_windows(t_s, accel_g, (window_s,))[0]


def hic_windows(t_s, accel_g, windows_s):
    """Compute HIC for several maximum window lengths in one pass over the pairs.

    Parameters
    ----------
    t_s : array_like
        Sample times, in s (strictly increasing; need not be uniform).
    accel_g : array_like
        Resultant acceleration at the head CG, in g (>= 0).
    windows_s : sequence of float
        Longest windows, in s; the record must span the longest one.

    Returns
    -------
    tuple of HicResult
        One per window, in the order given.
    """
    t = check_time_base(t_s)
    a = check_channel(accel_g, 'accel_g', t)
    if np.any(a < 0.0):
        i = int(np.argmax(a < 0.0))
        raise InputDataError(
            f'HIC needs the resultant acceleration (>= 0); accel_g is {a[i]} at sample {i} '
            f'(t = {t[i]:.9g} s)')
    return hic_windows_checked(t, a, windows_s)


def hic_windows_checked(t_s, accel_g, windows_s, cum_g_s=None):
    """:func:`hic_windows` of a time base and samples already checked, with ``accel_g >= 0``.

    For callers that checked them already (``evaluate_criteria``: a CriteriaInput's time
    base, and a resultant, which is >= 0 by construction); the windows and the record's span
    are still checked. ``cum_g_s``: the cumulative trapezoid of ``accel_g`` when the caller
    has it (``cumulative_trapezoid(accel_g, t_s, initial=0.0)``, computed otherwise).
    """
    windows = _check_windows(windows_s)
    for w in windows:
        check_duration(t_s, w, f'the {w * 1e3:g} ms HIC window')
    if cum_g_s is None:
        cum_g_s = cumulative_trapezoid(accel_g, t_s, initial=0.0)
    scanner = HicScanner(windows)
    scanner.scan_all(t_s, cum_g_s, accel_g)
    return scanner.results(t_s)


class HicScanner:
    """Running HIC search: windows ending at each new sample are the only new ones.

    The scanner keeps the best window of each length; :meth:`scan_all` searches a whole
    record, :meth:`scan_last` only the windows that end at the last sample of a growing
    buffer (what a streaming evaluation needs). Both give the result of a full search.

    Parameters
    ----------
    windows_s : sequence of float
        Longest windows, in s.
    """

    def __init__(self, windows_s):
        self.windows_s = _check_windows(windows_s)
        order = np.argsort(self.windows_s, kind='stable')
        self._order = order
        self._limits_s = np.ascontiguousarray(
            np.asarray(self.windows_s)[order] * (1.0 + WINDOW_RTOL))
        n = len(self.windows_s)
        self._best_value = np.full(n, -1.0)
        self._best_i = np.zeros(n, dtype=np.int64)
        self._best_j = np.zeros(n, dtype=np.int64)
        self._no_floors = np.full(n, -1.0)

    def scan_all(self, t_s, cum_g_s, accel_g):
        """Search every window of the record (times ``t_s``, samples ``accel_g``).

        ``cum_g_s`` is the cumulative trapezoid of ``accel_g`` (>= 0). The ends whose windows
        cannot beat the best so far, or the floor of their length, are skipped by the peak
        bound (``_PEAK_BOUND_FACTOR``, ``_full_window_floors``), with the same result.
        """
        step_min_s = float(np.min(np.diff(t_s))) if t_s.size > 1 else 1.0
        slack_g = _CUM_ROUNDING * float(cum_g_s[-1]) / step_min_s
        floors = _full_window_floors(t_s, cum_g_s, self._limits_s)
        _scan_windows(t_s, cum_g_s, 1, t_s.size, self._limits_s,
                      self._best_value, self._best_i, self._best_j, accel_g, slack_g, True,
                      floors)

    def scan_last(self, t_s, cum_g_s, n):
        """Search the windows ending at sample ``n - 1`` of buffers holding ``n`` samples."""
        _scan_windows(t_s, cum_g_s, n - 1, n, self._limits_s,
                      self._best_value, self._best_i, self._best_j, t_s, 0.0, False,
                      self._no_floors)

    def values(self):
        """Return the current best values, in the order of ``windows_s`` (-1 before any)."""
        out = np.empty_like(self._best_value)
        out[self._order] = self._best_value
        return out

    def results(self, t_s):
        """Return the best windows as HicResult objects, in the order of ``windows_s``."""
        results = [None] * len(self.windows_s)
        for k, original in enumerate(self._order):
            results[original] = HicResult(
                value=float(self._best_value[k]),
                t1_s=float(t_s[self._best_i[k]]),
                t2_s=float(t_s[self._best_j[k]]),
                window_s=float(self.windows_s[original]))
        return tuple(results)

    def best_times(self, t_s):
        """Return ``(t1_s, t2_s)`` of the best window of each length, order of ``windows_s``."""
        out = [None] * len(self.windows_s)
        for k, original in enumerate(self._order):
            out[original] = (float(t_s[self._best_i[k]]), float(t_s[self._best_j[k]]))
        return out


def _check_windows(windows_s):
    windows = tuple(float(w) for w in windows_s)
    if not windows:
        raise ParameterError('at least one HIC window is needed')
    for w in windows:
        if not np.isfinite(w) or w <= 0.0:
            raise ParameterError(f'HIC window must be positive and finite, got {w} s')
    return windows


_SCREEN_FACTOR = 1.0 - 1e-9
"""A window is evaluated exactly when d^5 >= (1 - 1e-9) * best^2 * L^3 (d = its integral, L =
its length): HIC > best is d^2.5 / L^1.5 > best, so the screen, free of division and square
root, never skips a window that could win (its rounding is ~1e-15, far below 1e-9)."""


_PEAK_BOUND_FACTOR = 1.0 + 1e-9
"""Windows ending at sample j are skipped when none can beat the best of its length or its
floor (``_full_window_floors``). With a_max the largest sample within the longest window
ending at j and D_k the integral over the longest window of length k ending there, a window
of length L <= limit_k and integral d <= D_k (a >= 0) has mean d / L <= a_max, so HIC =
d * mean^1.5 <= min(limit_k * a_max^2.5, D_k * a_max^1.5). The bound is raised by 1e-9 (twice)
and by the rounding of the cumulative integral (``_CUM_ROUNDING``), so it is never below a
computed value (a computed d is never above the computed D_k: C is non-decreasing and
rounding is monotonic): the scan returns the same windows as without it (a window replaces
the best only when strictly larger). a_max is a sliding maximum (a monotonic deque, O(N) in
all). In a whiplash record most ends lie where the head is slow to accelerate; the D_k
factor also prunes a flat record, where a_max is not much above the mean."""

_CUM_ROUNDING = 8.0 * np.finfo(np.float64).eps
"""Bound of the relative rounding of a difference of the cumulative integral (C_j - C_i)
against its largest value; divided by the shortest step it bounds the error of a mean, g."""

_FLOOR_FACTOR = 1.0 - 1e-9
"""A floor is a computed window value lowered by 1e-9 (a second computation of the same value
may round differently by ~1e-15), so it is below the value the scan computes for that window:
the scan's best is never below its floor."""


_BLOCK = 16
"""Starts screened together: the windows starting at i - 15..i and ending at j have
integrals d <= C_j - C_(i-15) and lengths L >= t_j - t_i, so when that pair fails the screen
every window of the block fails its own (d^5 and L^3 are monotonic in rounding too, and the
shortest window's threshold is the lowest of the block's): skipping it changes nothing.
Away from the end sample most blocks fail, so a scanned end costs ~1/16 of its pairs."""


@numba.njit(cache=True, nogil=True)
def _full_window_floors(t, cum, limits_s):
    """Return a floor of the best HIC of each window length: a value the scan will reach.

    For each length k (ascending), the value of the longest window of length <= limit_k
    with the largest integral (two pointers over the ends; with uniform sampling the best
    window of full length), times ``_FLOOR_FACTOR``; a longer length keeps at least the
    floor of a shorter one (its windows include them). The scan visits that window, so its
    best is never below the floor, and an end whose bound is below the floor cannot hold
    the best (-1: no floor, when the value is 0).
    """
    n_windows = limits_s.size
    floors = np.full(n_windows, -1.0)
    for k in range(n_windows):
        best_d, best_length_s = 0.0, 1.0
        i = 0
        for j in range(1, t.size):
            while t[j] - t[i] > limits_s[k]:
                i += 1
            d = cum[j] - cum[i]
            if i < j and d > best_d:
                best_d, best_length_s = d, t[j] - t[i]
        if best_d > 0.0:
            mean = best_d / best_length_s
            floors[k] = best_length_s * mean * mean * np.sqrt(mean) * _FLOOR_FACTOR
        if k > 0:
            floors[k] = max(floors[k], floors[k - 1])
    return floors


@numba.njit(cache=True, nogil=True)
def _scan_windows(t, cum, j_from, j_to, limits_s, best_value, best_i, best_j, accel,
                  slack_g, bounded, floors):
    """Update the best window of each length over the windows ending at j_from..j_to-1.

    ``limits_s`` is sorted ascending and already includes the rounding slack. Windows are
    visited by end j ascending, then start i descending, so the window length grows along
    the inner loop and a window past ``limits_s[k]`` is past it for every later i. The best
    value of a longer window is never below that of a shorter one (it has more windows to
    choose from), nor is its floor, so screening against the shortest window still open is
    enough. ``floors`` (non-decreasing, -1 for none): values the best of each length is known
    to reach; windows below them are screened out and ends bounded below them skipped.
    ``bounded``: skip the ends whose windows cannot win (``_PEAK_BOUND_FACTOR``; ``accel``
    holds the samples, ``slack_g`` the rounding allowance of a mean); needs ``j_from == 1``.
    """
    n_windows = limits_s.size
    threshold = np.empty(n_windows)
    for k in range(n_windows):
        b = max(best_value[k], floors[k])
        threshold[k] = b * b * _SCREEN_FACTOR if b >= 0.0 else -1.0
    queue = np.empty(t.size if bounded else 1, dtype=np.int64)   # sliding-max deque
    queue[0] = 0
    head, tail = 0, 1
    starts = np.zeros(n_windows, dtype=np.int64)   # first sample within each length
    for j in range(j_from, j_to):
        if bounded:     # skip j when no window ending there can win (_PEAK_BOUND_FACTOR)
            while tail > head and accel[queue[tail - 1]] <= accel[j]:
                tail -= 1
            queue[tail] = j
            tail += 1
            for k in range(n_windows):
                while t[j] - t[starts[k]] > limits_s[k]:
                    starts[k] += 1
            while queue[head] < starts[n_windows - 1]:
                head += 1
            peak = accel[queue[head]] * _PEAK_BOUND_FACTOR + slack_g
            peak_1_5 = peak * np.sqrt(peak)
            may_win = False
            for k in range(n_windows):
                integral = (cum[j] - cum[starts[k]]) * _PEAK_BOUND_FACTOR
                bound = min(limits_s[k] * peak, integral) * peak_1_5
                if bound > best_value[k] and bound >= floors[k]:
                    may_win = True
                    break
            if not may_win:
                continue
        _scan_end(j, t, cum, limits_s, best_value, best_i, best_j, threshold, floors)


@numba.njit(cache=True, nogil=True)
def _scan_end(j, t, cum, limits_s, best_value, best_i, best_j, threshold, floors):
    """Try the windows ending at sample j (start i descending), blocks screened first."""
    n_windows = limits_s.size
    longest_s = limits_s[n_windows - 1]
    t_end = t[j]
    c_end = cum[j]
    k_first = 0
    i = j - 1
    while i >= 0:
        length_s = t_end - t[i]
        if length_s > longest_s:
            break
        while length_s > limits_s[k_first]:
            k_first += 1
        lo = max(i - _BLOCK + 1, 0)
        d = c_end - cum[lo]         # the block's largest integral, over its longest window
        d2 = d * d
        if d2 * d2 * d < threshold[k_first] * (length_s * length_s * length_s):
            i = lo - 1              # no window starting in lo..i passes the screen
            continue
        d = c_end - cum[i]
        d2 = d * d
        if d2 * d2 * d >= threshold[k_first] * (length_s * length_s * length_s):
            mean = d / length_s
            value = length_s * mean * mean * np.sqrt(mean)
            for k in range(k_first, n_windows):
                if value > best_value[k]:
                    best_value[k] = value
                    best_i[k] = i
                    best_j[k] = j
                    b = max(value, floors[k])
                    threshold[k] = b * b * _SCREEN_FACTOR
        i -= 1
