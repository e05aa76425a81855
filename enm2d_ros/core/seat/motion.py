"""T1 motion from the seat model: integrate the torso once per pulse, hand T1 to the simulator.

Uncoupled by design (docs/seat.md): the neck's load at T1 does not act back on the torso, so
the torso is integrated once per pulse, its T1 motion tabulated, and every ENM-2D model (one
``simulate``, a ``simulate_many`` batch, the in-loop ``Stepper`` fed by the pulse generator)
takes the same :class:`~enm2d_ros.core.t1_motion.T1Motion` as for the rigid ride. The
compiled kernels see nothing new. ``t1_load`` lets a caller apply a known neck load to the
torso (used by tools/seat_study.py to measure what the coupling would change).

T1 = sled + relative part. The sled part is the pulse itself (exact, as in
:class:`~enm2d_ros.core.t1_motion.SeatRideMotion`); the relative part is the torso's, sampled
every ``sample_interval_ms`` (and at each pulse breakpoint) with its velocity and
acceleration computed from the torso's state and equations of motion at that sample
(never differentiated), quintic Hermite in between. With the torso held and no ramping the
relative part is zero and the motion is bit for bit the rigid ride.
"""

from dataclasses import dataclass

import numpy as np

from enm2d_ros.core.conventions import DEG_PER_RAD, MM_PER_M, MS_PER_S
from enm2d_ros.core.errors import ParameterError, SimulationError
from enm2d_ros.core.pulses import Pulse
from enm2d_ros.core.seat import torso
from enm2d_ros.core.seat.config import SeatConfig, load_seat
from enm2d_ros.core.seat.torso import TorsoSeatModel
from enm2d_ros.core.t1_motion import (
    SampledT1Motion,
    SeatRideMotion,
    T1Motion,
    T1Samples,
    sled_ride,
)

RK4_STEP_S = 10e-6
"""Largest RK4 step of the torso integration, s (h * omega ~ 5e-4 for the stiffest mode)."""


@dataclass(frozen=True)
class SeatHistory:
    """The torso's state at the table's samples (SI).

    Attributes
    ----------
    t_s : ndarray (N,)
    q, qd, qdd : ndarray (N, 3)
        Coordinates phi_rad, s_m, beta_rad, their rates and accelerations (EOM).
    compression_m, contact_force_n : ndarray (N,)
        Foam compression and force.
    t1_pos, t1_vel, t1_acc : ndarray (N, 3)
        T1 relative to the sled from the start (x_m, z_m, pitch_rad) and its derivatives,
        exact (torso.t1_kinematics).
    """

    t_s: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    compression_m: np.ndarray
    contact_force_n: np.ndarray
    t1_pos: np.ndarray
    t1_vel: np.ndarray
    t1_acc: np.ndarray


def _sample_times(pulse, t_end_s, step_s):
    n = int(np.ceil(t_end_s / step_s - 1e-9))
    grid = np.minimum(np.arange(n + 1) * step_s, t_end_s)
    points = [p for p in pulse.breakpoints_s if 0.0 < p < t_end_s]
    return np.unique(np.concatenate([grid, points, [0.0, t_end_s]]))


def integrate_torso(model, pulse, t_s, t1_load=None):
    """Integrate the torso from rest at its initial pose; return a :class:`SeatHistory`.

    Classical RK4 (torso.rk4_run), each sample interval in equal steps of at most
    :data:`RK4_STEP_S`; the accelerations at the samples come from the equations of motion
    at the sampled state.

    Parameters
    ----------
    model : TorsoSeatModel
    pulse : Pulse
    t_s : ndarray
        Increasing sample times, from 0 (the start, at rest); pulse breakpoints among them.
    t1_load : callable or None
        ``t1_load(t_s) -> (n, 3)`` array of (fx_n, fz_n, my_nm): a load on the torso at T1.

    Raises
    ------
    SimulationError
        The state became non-finite (with the time of the interval).
    """
    n = t_s.size
    q = np.tile(model.q0, (n, 1))
    qd = np.zeros((n, 3))
    substeps = np.maximum(1, np.ceil(np.diff(t_s) / RK4_STEP_S - 1e-9)).astype(np.int64)
    steps = np.repeat(np.arange(n - 1), 2 * substeps)
    within = np.arange(steps.size) - np.repeat(np.cumsum(2 * substeps) - 2 * substeps,
                                                2 * substeps) + 1
    half = np.concatenate([[t_s[0]], t_s[steps] + (t_s[steps + 1] - t_s[steps]) * within
                           / (2 * substeps[steps])])
    accel = np.asarray(pulse.accel_mps2(half), dtype=float)
    loads = (np.zeros((half.size, 3)) if t1_load is None
             else np.asarray(t1_load(half), dtype=float).reshape(half.size, 3))
    if model.free_index.size:
        if not torso.rk4_run(model.par, t_s, substeps, accel, loads, q, qd):
            bad = int(np.argmax(~np.all(np.isfinite(q), axis=1)))
            raise SimulationError(f'seat model {model.config.name!r}: torso state not finite '
                                  f'near t = {t_s[bad]:g} s', float(t_s[bad]))
    at_samples = np.asarray(pulse.accel_mps2(t_s), dtype=float)
    sample_loads = (np.zeros((n, 3)) if t1_load is None
                    else np.asarray(t1_load(t_s), dtype=float).reshape(n, 3))
    qdd, compression, force = np.zeros((n, 3)), np.zeros(n), np.zeros(n)
    t1_pos, t1_vel, t1_acc = np.zeros((n, 3)), np.zeros((n, 3)), np.zeros((n, 3))
    torso.sample_outputs(model.par, q, qd, at_samples, sample_loads, qdd, compression, force,
                         t1_pos, t1_vel, t1_acc)
    return SeatHistory(t_s, q, qd, qdd, compression, force, t1_pos, t1_vel, t1_acc)


class SeatT1Motion(T1Motion):
    """T1 motion of the torso in the seat under a sled pulse (module docstring).

    Parameters
    ----------
    seat : SeatConfig, TorsoSeatModel, str or os.PathLike
        The seat (a seat file path is loaded with :func:`~.config.load_seat`).
    pulse : Pulse
        The sled pulse along +X.
    t_end_s : float
        Last time the motion is needed, s (the torso is integrated from 0 to there).
    sample_interval_s : float, optional
        Table step, s (default: the seat file's ``sample_interval_ms``).
    t1_load : callable, optional
        ``t1_load(t_s) -> (n, 3)`` array of (fx_n, fz_n, my_nm) at the times ``t_s``: a load
        on the torso at T1 (global axes), e.g. the neck's, to measure the coupling.
    """

    start_s = 0.0

    def __init__(self, seat, pulse, t_end_s, sample_interval_s=None, t1_load=None):
        if not isinstance(pulse, Pulse):
            raise ParameterError(f'SeatT1Motion needs a Pulse, got {type(pulse).__name__}')
        if isinstance(seat, TorsoSeatModel):
            self.model = seat
        elif isinstance(seat, SeatConfig):
            self.model = TorsoSeatModel(seat)
        else:
            self.model = TorsoSeatModel(load_seat(seat))
        self.config = self.model.config
        self.pulse = pulse
        t_end_s = float(t_end_s)
        if not t_end_s > 0.0:
            raise ParameterError(f'SeatT1Motion: t_end_s must be > 0, got {t_end_s!r}')
        self._end_s = t_end_s
        step = self.config.sample_interval_s if sample_interval_s is None else sample_interval_s
        if self.config.is_rigid_ride:
            self.history = None
            self._relative = None
            self._contact_changes = ()
            return
        t = _sample_times(pulse, t_end_s, float(step))
        self.history = integrate_torso(self.model, pulse, t, t1_load)
        h = self.history
        self._relative = SampledT1Motion(T1Samples(t, h.t1_pos, h.t1_vel, h.t1_acc),
                                         source=f'seat model {self.config.name}')
        touching = h.compression_m > 0.0
        self._contact_changes = tuple(float(x) for x in t[1:][touching[1:] != touching[:-1]])

    def _evaluate(self, t):
        pos, vel, acc = sled_ride(self.pulse, t)
        if self._relative is not None:
            samples = self._relative.sample(t)
            pos += samples.pos
            vel += samples.vel
            acc += samples.acc
        return pos, vel, acc

    @property
    def breakpoints_s(self):  # noqa: D102 (documented on T1Motion)
        return tuple(sorted(set(self.pulse.breakpoints_s) | set(self._contact_changes)))

    @property
    def end_s(self):  # noqa: D102
        return self._end_s

    def describe(self):  # noqa: D102
        return (f'T1 from the {self.config.describe()}, driven by the {self.pulse.describe()}'
                f'{"" if self.history is None else ", uncoupled (neck loads not on the torso)"}')

    def peaks(self):
        """Peak T1 values relative to the start: a dict in display units (deg, mm)."""
        if self.history is None:
            return {'t1_pitch_min_deg': 0.0, 't1_pitch_max_deg': 0.0, 't1_dz_max_mm': 0.0,
                    't1_dz_min_mm': 0.0, 'contact_force_max_n': 0.0}
        rel = self._relative.samples.pos
        return {'t1_pitch_min_deg': float(rel[:, 2].min() * DEG_PER_RAD),
                't1_pitch_max_deg': float(rel[:, 2].max() * DEG_PER_RAD),
                't1_dz_max_mm': float(rel[:, 1].max() * MM_PER_M),
                't1_dz_min_mm': float(rel[:, 1].min() * MM_PER_M),
                'contact_force_max_n': float(self.history.contact_force_n.max())}


def pulse_t1_motion(pulse, seat=None, t_end_s=None):
    """Return T1's motion under a sled pulse: the rigid ride, or the seat model to ``t_end_s``.

    The one choice ``enm2d simulate [--t1-model]``, the pulse generator (``source: pulse`` /
    ``seat_model``) and a sweep's runs (``seat:``) make: without ``seat`` T1 rides the sled
    (``SeatRideMotion``), with one (a seat file path or SeatConfig) it is the seat model's T1.
    """
    if seat is None:
        return SeatRideMotion(pulse)
    return SeatT1Motion(seat, pulse, t_end_s)


def seat_t1_motion(seat, pulse, t_end_s, **kwargs):
    """Shortcut for :class:`SeatT1Motion` (seat file path, SeatConfig or model)."""
    return SeatT1Motion(seat, pulse, t_end_s, **kwargs)


def describe_peaks(motion):
    """One line of a seat motion's T1 peaks, for the CLI and the tools."""
    p = motion.peaks()
    return (f'T1 from the seat: pitch {p["t1_pitch_min_deg"]:+.2f} .. '
            f'{p["t1_pitch_max_deg"]:+.2f} deg, ramping dz {p["t1_dz_min_mm"]:+.1f} .. '
            f'{p["t1_dz_max_mm"]:+.1f} mm, peak foam force {p["contact_force_max_n"]:.0f} N '
            f'(over {motion.end_s * MS_PER_S:g} ms)')
