"""The check every sampled signal's time axis passes: 1-D, finite, strictly increasing.

Low in core (numpy and core.errors only) so that the T1 motion, pulse, criteria, report and
identification readers share it; each caller gives its own message prefix.
"""

import numpy as np

from enm2d_ros.core.errors import InputDataError


def check_time_axis(t_s, where, min_size=2, index='row'):
    """Return the times as a float array after checking them.

    Parameters
    ----------
    t_s : array_like
        Sample times in s.
    where : str
        What the times belong to; every message starts with ``'<where>: '``.
    min_size : int
        Fewest samples accepted.
    index : str
        Word naming a position in the messages (``'row'`` or ``'sample'``, 0-based).

    Returns
    -------
    ndarray
        ``np.asarray(t_s, dtype=float)`` (no copy when it already is one).

    Raises
    ------
    InputDataError
        Not 1-D or fewer than ``min_size`` samples, a non-finite time, or a time not after
        the one before it; the message names the first bad position and its times.
    """
    t = np.asarray(t_s, dtype=float)
    if t.ndim != 1 or t.size < min_size:
        raise InputDataError(f'{where}: needs a 1-D time array of at least {min_size} '
                             f'samples, got shape {t.shape}')
    if not np.isfinite(t).all():
        bad = np.flatnonzero(~np.isfinite(t))
        raise InputDataError(f'{where}: non-finite time ({t[bad[0]]!r}) at {index} '
                             f'{int(bad[0])}')
    steps = np.diff(t)
    if not (steps > 0.0).all():
        bad = np.flatnonzero(steps <= 0.0)
        k = int(bad[0]) + 1
        if t[k] == t[k - 1]:
            detail = (f'duplicated time: {index}s {k - 1} and {k} are both at '
                      f't = {t[k]:.9g} s')
        else:
            detail = (f'not sorted: {index} {k} (t = {t[k]:.9g} s) comes after {index} '
                      f'{k - 1} (t = {t[k - 1]:.9g} s)')
        raise InputDataError(f'{where}: time not strictly increasing at {index} {k}; '
                             f'{detail}')
    return t
