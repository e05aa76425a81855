"""The control law of an active head restraint: sense, trigger, deploy, hold (pure).

An electronically triggered active head restraint (Mercedes NECK-PRO, BMW's crash-active
head restraint) senses a rear impact, fires, and moves the restraint's front forward and up
towards the back of the head before the head moves rearward into it; then it stays there.
This module is that law as a loop participant (core/loop.py): :class:`ActiveHeadRestraint`
is a controller ``(LoopSense) -> LoopInput(restraint_pose=...)``, the same function offline
(``simulate_closed_loop``) and in the ROS node ``enm2d_active_head_restraint``.

The law, exactly
    Sense: the seat's x-acceleration, +X forward (a rear impact pushes the seat forward),
    taken as T1's x-acceleration of the sample (``sense.t1_acc[0]``), which is the seat's
    when T1 rides the seat (``SeatRideMotion``).

    Trigger (counted on samples): a run of consecutive samples with acceleration strictly
    above ``trigger_accel_mps2`` starts at its first sample t_a; the law triggers at the
    first sample t_k of that run with ``t_k - t_a >= hold_s`` (1 ns tolerance: stamps are
    integer ns). A sample at or below the threshold ends the run. Once triggered it stays
    triggered until :meth:`ActiveHeadRestraint.reset`. With ``hold_s = 0`` the first
    sample above the threshold triggers.

    Deploy: from ``t_0 = trigger + delay_s`` over ``travel_s`` the pose moves along
    ``s(tau)``, ``tau = (t - t_0) / travel_s``, to the stroke, and holds it:

        pose(t) = s(tau) * (stroke_forward_m, stroke_up_m, rotation_rad),  s = 0 before t_0,
                  s = 1 from t_0 + travel_s on (1 ns tolerance)

    ``cycloidal``: ``s = tau - sin(2 pi tau) / (2 pi)``: velocity and acceleration zero at
    both ends, peak velocity ``2 * stroke / travel`` at mid-travel (a cam profile: no jerk
    spike at the ends). ``linear``: ``s = tau``, constant velocity ``stroke / travel``.

    The pose (dx forward, dz up, pitch about +Y) is the restraint's offset and rotation
    from its design position in the seat frame (``Stepper.set_restraint_pose``); each sample's
    pose is held over the next interval (zero-order hold, docs/core.md "Closed loop").

Parameters come from ``config/active_restraints/*.yaml`` (:func:`load_active_restraint`):
every key names its unit, and ``sources`` says for every value where it comes from, or
that it is illustrative (not read in a source).
"""

import math
import os
from dataclasses import dataclass

from enm2d_ros.core.conventions import DEG_PER_RAD, MM_PER_M, MS_PER_S
from enm2d_ros.core.errors import ParameterError
from enm2d_ros.core.loop import LoopInput
from enm2d_ros.core.yaml_io import finite_number, read_yaml

PROFILES = ('cycloidal', 'linear')

TIME_TOLERANCE_S = 1e-9
"""Tolerance of the law's time comparisons (hold, end of travel), s: stamps are integer ns."""

# YAML key -> (field, factor from the file unit to SI)
_NUMBERS = {
    'trigger_accel_mps2': ('trigger_accel_mps2', 1.0),
    'hold_ms': ('hold_s', 1.0 / MS_PER_S),
    'delay_ms': ('delay_s', 1.0 / MS_PER_S),
    'travel_ms': ('travel_s', 1.0 / MS_PER_S),
    'stroke_forward_mm': ('stroke_forward_m', 1.0 / MM_PER_M),
    'stroke_up_mm': ('stroke_up_m', 1.0 / MM_PER_M),
    'rotation_deg': ('rotation_rad', 1.0 / DEG_PER_RAD),
}
_OPTIONAL = {'rotation_deg': 0.0, 'profile': 'cycloidal'}
_KEYS = ('name', 'source', 'profile', 'sources') + tuple(_NUMBERS)
VALUE_KEYS = tuple(_NUMBERS) + ('profile',)
"""Keys of the file that carry the law's values (a sweep varies these: ``profile`` by level)."""


@dataclass(frozen=True)
class ActiveRestraintParams:
    """Parameters of the active head restraint law, SI (module docstring).

    Parameters
    ----------
    name, source : str
    trigger_accel_mps2 : float
        Threshold on the seat's x-acceleration (+X forward), m/s^2 (> 0).
    hold_s : float
        How long the acceleration must stay above the threshold, s (>= 0).
    delay_s : float
        Actuation delay from the trigger to the start of the motion, s (>= 0).
    travel_s : float
        Duration of the motion, s (> 0).
    stroke_forward_m, stroke_up_m : float
        Offset of the restraint at the end of the motion, forward and up, m.
    rotation_rad : float
        Its rotation about +Y about the restraint's design top end (conventions.py's sign:
        positive tilts its top towards the head), rad.
    profile : {'cycloidal', 'linear'}
    sources : tuple of (key, text)
        Where each value comes from, by YAML key ('illustrative' where no source).
    """

    name: str
    source: str
    trigger_accel_mps2: float
    hold_s: float
    delay_s: float
    travel_s: float
    stroke_forward_m: float
    stroke_up_m: float
    rotation_rad: float = 0.0
    profile: str = 'cycloidal'
    sources: tuple = ()


def _check(key, ok, rule, value):
    if not ok:
        raise ParameterError(f'{key}: {rule}, got {value!r}')


def active_restraint_from_dict(raw, where='active restraint'):
    """Build :class:`ActiveRestraintParams` from the file layout.

    Raises ParameterError naming ``where`` (the file) and the key.
    """
    if not isinstance(raw, dict):
        raise ParameterError(f'{where}: expected a mapping, got {type(raw).__name__}')
    for key in raw:
        if key not in _KEYS:
            raise ParameterError(f'{where}: {key}: unknown key (expected some of '
                                 f'{list(_KEYS)})')
    raw = {**_OPTIONAL, **raw}
    for key in _KEYS:
        if key not in raw:
            raise ParameterError(f'{where}: {key}: missing')
    for key in ('name', 'source'):
        if not isinstance(raw[key], str) or not raw[key].strip():
            raise ParameterError(f'{where}: {key}: expected a non-empty text')
    fields = {name: finite_number(where, key, raw[key]) * factor
              for key, (name, factor) in _NUMBERS.items()}
    try:
        _check('profile', raw['profile'] in PROFILES, f'expected one of {PROFILES}',
               raw['profile'])
        _check('trigger_accel_mps2', fields['trigger_accel_mps2'] > 0.0, 'must be positive',
               raw['trigger_accel_mps2'])
        for key in ('hold_ms', 'delay_ms'):
            _check(key, raw[key] >= 0.0, 'must be >= 0', raw[key])
        _check('travel_ms', raw['travel_ms'] > 0.0, 'must be positive', raw['travel_ms'])
        _check('rotation_deg', abs(raw['rotation_deg']) < 45.0, 'must lie within +-45 deg',
               raw['rotation_deg'])
        _check('stroke_forward_mm', any(raw[k] != 0.0 for k in (
            'stroke_forward_mm', 'stroke_up_mm', 'rotation_deg')),
            'stroke_forward_mm, stroke_up_mm and rotation_deg are all 0 (nothing moves)',
            raw['stroke_forward_mm'])
        sources = raw['sources']
        if not isinstance(sources, dict) or not all(
                isinstance(k, str) and isinstance(v, str) and v.strip()
                for k, v in sources.items()):
            raise ParameterError('sources: expected a mapping of key -> non-empty text')
        for key in sources:
            _check(f'sources.{key}', key in VALUE_KEYS, 'not a value key of the law', key)
        for key in VALUE_KEYS:
            if key not in sources:
                raise ParameterError(f"sources.{key}: missing (every value names its source, "
                                     "or says 'illustrative')")
    except ParameterError as error:
        raise ParameterError(f'{where}: {error}') from None
    return ActiveRestraintParams(
        name=raw['name'].strip(), source=' '.join(raw['source'].split()),
        profile=raw['profile'],
        sources=tuple((k, ' '.join(v.split())) for k, v in sources.items()), **fields)


def load_active_restraint(path):
    """Load and validate an active head restraint file (``config/active_restraints``).

    Raises
    ------
    ParameterError
        Unreadable file, a missing or unknown key, a value out of range or without a
        source; the message names the file and the key.
    """
    path = os.fspath(path)
    return active_restraint_from_dict(read_yaml(path, 'active restraint file'), path)


def profile_position(profile, tau):
    """Normalised position ``s(tau)`` of a velocity profile, ``tau`` in [0, 1]."""
    if profile == 'linear':
        return tau
    return tau - math.sin(2.0 * math.pi * tau) / (2.0 * math.pi)


def pose_at(params, t_s, trigger_time_s):
    """Return the restraint pose ``(dx_m, dz_m, pitch_rad)`` at ``t_s`` (module docstring).

    ``trigger_time_s`` None (not triggered): the design pose (0, 0, 0).
    """
    if trigger_time_s is None:
        return (0.0, 0.0, 0.0)
    elapsed = t_s - (trigger_time_s + params.delay_s)
    if elapsed <= TIME_TOLERANCE_S:
        return (0.0, 0.0, 0.0)
    if elapsed >= params.travel_s - TIME_TOLERANCE_S:
        s = 1.0
    else:
        s = profile_position(params.profile, elapsed / params.travel_s)
    return (s * params.stroke_forward_m, s * params.stroke_up_m, s * params.rotation_rad)


class ActiveHeadRestraint:
    """The active head restraint as a loop controller: ``(LoopSense) -> LoopInput``.

    Parameters
    ----------
    params : ActiveRestraintParams

    Attributes
    ----------
    trigger_time_s : float or None
        The sample time at which the law triggered; None until it does.
    """

    def __init__(self, params):
        if not isinstance(params, ActiveRestraintParams):
            raise ParameterError('ActiveHeadRestraint needs ActiveRestraintParams, got '
                                 f'{type(params).__name__}')
        self.params = params
        self.trigger_time_s = None
        self._above_since_s = None

    def reset(self):
        """Forget the trigger (the start of a run)."""
        self.trigger_time_s = None
        self._above_since_s = None

    def __call__(self, sense):
        """Sense the seat's x-acceleration at ``sense.t_s``; return the pose to hold."""
        t_s = sense.t_s
        if self.trigger_time_s is None:
            p = self.params
            if sense.t1_acc[0] > p.trigger_accel_mps2:
                if self._above_since_s is None:
                    self._above_since_s = t_s
                if t_s - self._above_since_s >= p.hold_s - TIME_TOLERANCE_S:
                    self.trigger_time_s = t_s
            else:
                self._above_since_s = None
        return LoopInput(restraint_pose=pose_at(self.params, t_s, self.trigger_time_s))

    def describe(self):
        """One line: the law's name and numbers."""
        p = self.params
        return (f'active head restraint {p.name!r}: trigger above '
                f'{p.trigger_accel_mps2:g} m/s^2 for {p.hold_s * MS_PER_S:g} ms, delay '
                f'{p.delay_s * MS_PER_S:g} ms, stroke {p.stroke_forward_m * MM_PER_M:g} mm '
                f'forward, {p.stroke_up_m * MM_PER_M:g} mm up, '
                f'{p.rotation_rad * DEG_PER_RAD:g} deg in {p.travel_s * MS_PER_S:g} ms '
                f'({p.profile})')
