"""Input checks shared by every criterion: one time base, finite samples, equal lengths.

Each check raises :class:`~enm2d_ros.core.errors.InputDataError` with a message that names
the channel, the sample index and its time, so that the input can be fixed without reading
the code.
"""

import numpy as np

from enm2d_ros.core.errors import InputDataError
from enm2d_ros.core.time_axis import check_time_axis

UNIFORM_STEP_RTOL = 1e-4
"""Largest relative deviation of one time step from the mean step that still counts as
uniform sampling (filters need it). It allows times rounded to 9 significant digits in a
CSV file and rejects a dropped sample or a variable step."""

WINDOW_RTOL = 1e-6
"""Relative slack on every window length (HIC windows, the NIC window, record lengths): a
window counts as no longer than W when its length is at most W * (1 + WINDOW_RTOL), so that
rounding in a time column cannot drop the full-length window."""


def _at(t_s, index):
    if t_s is None:
        return f'sample {index}'
    return f'sample {index} (t = {t_s[index]:.9g} s)'


def check_time_base(t_s, name='t_s'):
    """Return the time base as a float array after checking it.

    Parameters
    ----------
    t_s : array_like
        Sample times in s: one-dimensional, finite, strictly increasing, at least 2 samples.
    name : str
        Channel name used in error messages.

    Returns
    -------
    ndarray
        The times as a contiguous float64 array.
    """
    return check_time_axis(_as_float_array(t_s, name), f'time base {name}', index='sample')


def check_channel(values, name, t_s):
    """Return a signal as a float array after checking it against its time base.

    Parameters
    ----------
    values : array_like
        Samples of one channel, one per time in ``t_s``.
    name : str
        Channel name used in error messages.
    t_s : ndarray
        The already checked time base, in s.

    Returns
    -------
    ndarray
        The samples as a contiguous float64 array.
    """
    x = _as_float_array(values, name)
    if x.size != t_s.size:
        raise InputDataError(
            f'channel {name} has {x.size} samples but the time base has {t_s.size}')
    _check_finite(x, name, t_s)
    return x


def check_duration(t_s, duration_s, what):
    """Raise unless the record ``t_s`` spans at least ``duration_s`` (within WINDOW_RTOL).

    Parameters
    ----------
    t_s : ndarray
        Checked time base, in s.
    duration_s : float
        Needed span, in s.
    what : str
        What needs it, for the message (for example ``'the HIC36 window'``).
    """
    span_s = float(t_s[-1] - t_s[0])
    if span_s < duration_s * (1.0 - WINDOW_RTOL):
        raise InputDataError(
            f'the record is too short for {what}: it spans {span_s * 1e3:.6g} ms '
            f'(t = {t_s[0]:.9g} .. {t_s[-1]:.9g} s), {duration_s * 1e3:.6g} ms are needed')


def uniform_step_s(t_s, rtol=UNIFORM_STEP_RTOL):
    """Return the sampling step of a uniformly sampled time base, or raise.

    Parameters
    ----------
    t_s : ndarray
        Checked time base, in s.
    rtol : float
        Largest relative deviation of a step from the mean step.

    Returns
    -------
    float
        The mean step ``(t[-1] - t[0]) / (n - 1)``, in s.
    """
    mean_step_s = float(t_s[-1] - t_s[0]) / (t_s.size - 1)
    deviation = np.abs(np.diff(t_s) - mean_step_s)
    i = int(np.argmax(deviation))
    if deviation[i] > rtol * mean_step_s:
        raise InputDataError(
            'channel filtering needs uniform sampling, but the step from sample '
            f'{i} (t = {t_s[i]:.9g} s) to sample {i + 1} is {t_s[i + 1] - t_s[i]:.9g} s '
            f'while the mean step is {mean_step_s:.9g} s; resample the record or evaluate '
            'with filtering off')
    return mean_step_s


def _as_float_array(values, name):
    try:
        x = np.ascontiguousarray(values, dtype=float)
    except (TypeError, ValueError) as error:
        raise InputDataError(f'channel {name} is not numeric: {error}') from None
    if x.ndim != 1:
        raise InputDataError(f'channel {name} must be one-dimensional, got shape {x.shape}')
    return x


def _check_finite(x, name, t_s):
    if np.isfinite(x).all():      # the common case first: half the cost of locating a bad one
        return
    bad = ~np.isfinite(x)
    i = int(np.argmax(bad))
    raise InputDataError(
        f'channel {name} has a non-finite value ({x[i]}) at {_at(t_s, i)}; '
        f'{int(bad.sum())} non-finite sample(s) in all')
