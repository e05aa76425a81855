"""Four-case criteria of the form N = x / x_int + y / y_int (Nkm, Nij).

The intercepts take the sign of the load they normalise, so each case is >= 0. A sample
belongs to exactly one case, chosen by the signs of x and y; zero counts as positive
(x = 0 is on the x >= 0 side, y = 0 on the y >= 0 side). A case with no sample is 0 with
no time.
"""

from dataclasses import dataclass

import numba
import numpy as np

from enm2d_ros.core.criteria.validation import check_channel, check_time_base
from enm2d_ros.core.errors import InputDataError, ParameterError

QUADRANTS = ((True, True), (True, False), (False, True), (False, False))
"""Quadrant order used throughout: (x >= 0, y >= 0), (x >= 0, y < 0), (x < 0, y >= 0),
(x < 0, y < 0)."""


@dataclass(frozen=True)
class CasePeak:
    """Maximum of one case over the record.

    Attributes
    ----------
    value : float
        Largest value of the case (0.0 if no sample fell in it).
    t_s : float or None
        Time of the first sample with that value, in s (None if no sample fell in it).
    """

    value: float
    t_s: float | None


class CaseResult:
    """Base of the four-case result dataclasses (NkmResult, NijResult).

    Each has one CasePeak field per case, named as in its case tuple, then ``max_value``
    and ``max_case``.
    """

    __slots__ = ()

    def case(self, name):
        """Return the CasePeak of case ``name``."""
        return getattr(self, name)


def quadrant_series(x, y, x_pos, x_neg, y_pos, y_neg):
    """Return the per-sample criterion value and quadrant index (0..3, QUADRANTS order).

    Parameters
    ----------
    x, y : ndarray
        The two loads (same length).
    x_pos, x_neg, y_pos, y_neg : float
        Intercepts for x >= 0, x < 0, y >= 0, y < 0 (x_neg, y_neg negative).

    Returns
    -------
    values : ndarray
        x / x_int + y / y_int with the intercepts of each sample's quadrant (>= 0).
    quadrant : ndarray of int
        Index into QUADRANTS.
    """
    x = np.ascontiguousarray(x, dtype=float)
    y = np.ascontiguousarray(y, dtype=float)
    if x.ndim != 1 or x.shape != y.shape:       # the kernel reads y[i] for every x[i]
        raise InputDataError(f'the two loads need one value per sample each, got shapes '
                             f'{x.shape} and {y.shape}')
    return _quadrant_series(x, y, float(x_pos), float(x_neg), float(y_pos), float(y_neg))


def quadrant_value(x, y, x_pos, x_neg, y_pos, y_neg):
    """Scalar form of :func:`quadrant_series`: ``(value, quadrant)`` for one sample."""
    if x >= 0.0:
        x_part = x / x_pos
        quadrant = 0
    else:
        x_part = x / x_neg
        quadrant = 2
    if y >= 0.0:
        return x_part + y / y_pos, quadrant
    return x_part + y / y_neg, quadrant + 1


_quadrant_value = numba.njit(quadrant_value, inline='always')


@numba.njit(cache=True, nogil=True)
def _quadrant_series(x, y, x_pos, x_neg, y_pos, y_neg):
    """:func:`quadrant_value` of every sample, one pass (numpy took 6 temporaries: 6x)."""
    values = np.empty(x.size)
    quadrant = np.empty(x.size, dtype=np.int64)
    for i in range(x.size):
        values[i], quadrant[i] = _quadrant_value(x[i], y[i], x_pos, x_neg, y_pos, y_neg)
    return values, quadrant


def quadrant_peaks(t_s, values, quadrant):
    """Return the CasePeak of each quadrant, in QUADRANTS order.

    Parameters
    ----------
    t_s : ndarray
        Sample times, in s.
    values, quadrant : ndarray
        Output of :func:`quadrant_series`.

    Returns
    -------
    tuple of CasePeak
    """
    first = _first_maxima(np.ascontiguousarray(values, dtype=float),
                          np.ascontiguousarray(quadrant, dtype=np.int64))
    return tuple(CasePeak(0.0, None) if i < 0 else CasePeak(float(values[i]), float(t_s[i]))
                 for i in first)


@numba.njit(cache=True, nogil=True)
def _first_maxima(values, quadrant):
    """Return, per quadrant, the first sample holding its largest value (-1: no sample).

    One pass for the four cases (four masked argmax calls cost 15x more on 3,000 samples);
    a later sample replaces the best only when strictly larger, as argmax keeps the first.
    """
    first = np.full(4, -1, dtype=np.int64)
    for i in range(values.size):
        q = quadrant[i]
        if first[q] < 0 or values[i] > values[first[q]]:
            first[q] = i
    return first


def best_case(values):
    """Return the index of the largest case value (the first in QUADRANTS order on a tie).

    Parameters
    ----------
    values : sequence of float
        One value per case, in QUADRANTS order (the CasePeak values, or running maxima).

    Returns
    -------
    int
    """
    return max(range(len(values)), key=lambda q: (values[q], -q))


def checked_loads(t_s, x, x_name, y, y_name):
    """Return the time base and the two loads as float arrays after checking them.

    Parameters
    ----------
    t_s : array_like
        Sample times, in s.
    x, y : array_like
        The two loads, one value per sample.
    x_name, y_name : str
        Their channel names, for error messages.

    Returns
    -------
    t_s, x, y : ndarray
    """
    t = check_time_base(t_s)
    return t, check_channel(x, x_name, t), check_channel(y, y_name, t)


def quadrant_result(result_cls, cases, t_s, values, quadrant):
    """Return the four-case result of a series from :func:`quadrant_series`.

    Parameters
    ----------
    result_cls : type
        A CaseResult dataclass built as ``result_cls(*peaks, max_value=, max_case=)``.
    cases : tuple of str
        Its case names, in QUADRANTS order.
    t_s : ndarray
        Sample times, in s.
    values, quadrant : ndarray
        Output of :func:`quadrant_series`.

    Returns
    -------
    result_cls
    """
    peaks = quadrant_peaks(t_s, values, quadrant)
    best = best_case([peak.value for peak in peaks])
    return result_cls(*peaks, max_value=peaks[best].value, max_case=cases[best])


def check_intercepts(owner, positive, negative):
    """Raise ParameterError unless each named intercept is finite with the required sign.

    Parameters
    ----------
    owner : str
        Name of the intercept set, for the message.
    positive, negative : dict
        Field name -> value, for intercepts that must be > 0 and < 0 respectively.
    """
    for name, value in positive.items():
        if not np.isfinite(value) or value <= 0.0:
            raise ParameterError(f'{owner}.{name} must be positive and finite, got {value}')
    for name, value in negative.items():
        if not np.isfinite(value) or value >= 0.0:
            raise ParameterError(f'{owner}.{name} must be negative and finite, got {value}')
