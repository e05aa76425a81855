"""The closed loop offline: a controller steps with the model, sample by sample.

A loop participant (a controller, an active seat, a rig) sees the model's state at each
T1 sample t_k and answers with its input for [t_k, t_(k+1)], held over the interval
(zero-order hold), the contract of a ros2_control ``update``. This module is that loop in
pure numpy, the offline twin of the ROS lockstep (docs/core.md "Closed loop"):

    controller.reset()                      (if it has one)
    row_0 = stepper.reset(t_0, sample 0)    (design restraint pose, zero wrench)
    for k in 0 .. n-1:
        inp_k = controller(LoopSense.from_row(t_k, sample k, row_k, channels))
        if k < n-1:
            stepper.set_restraint_pose(*wire_pose(inp_k.restraint_pose))
            row_(k+1) = stepper.advance(t_(k+1), sample k+1, head_wrench=inp_k.head_wrench)

The controller is called at every sample, the last one too (its answer there is recorded,
never applied). The dynamics node makes the same calls with the same floats, so a run over
the network at real-time factor 0 equals :func:`simulate_closed_loop` bit for bit: what the
node receives is what :class:`LoopSense` holds (the T1 sample it integrated, the joint
state it published), and the restraint's pitch reaches it through the PoseStamped
quaternion, which :func:`wire_pose` reproduces (conventions.pitch_to_quaternion).

A controller is any callable ``controller(sense) -> LoopInput``; if it has a ``reset()``
method, that is called at the start of every run, so two runs in a row are identical.
"""

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from enm2d_ros.core import _t1_input
from enm2d_ros.core.conventions import pitch_to_quaternion, quaternion_to_pitch
from enm2d_ros.core.errors import InputDataError
from enm2d_ros.core.outputs import (
    JOINT_POSITION_CHANNELS,
    JOINT_VELOCITY_CHANNELS,
    RESTRAINT_POSE_COLUMNS,
)
from enm2d_ros.core.simulate import SimulationResult, Stepper
from enm2d_ros.core.t1_motion import T1Samples

INPUT_COLUMNS = ('head_fx_n', 'head_fz_n', 'head_my_nm') + RESTRAINT_POSE_COLUMNS
"""Columns of :attr:`ClosedLoopResult.inputs`: LoopInput.head_wrench, then restraint_pose."""


def _triple(value, what):
    """Return ``value`` as a tuple of 3 finite floats; InputDataError naming ``what``."""
    if type(value) is tuple and len(value) == 3:        # the common case, checked fast
        a, b, c = value
        if (type(a) is float and type(b) is float and type(c) is float
                and math.isfinite(a) and math.isfinite(b) and math.isfinite(c)):
            return value
    try:
        items = tuple(value)
    except TypeError:
        raise InputDataError(f'{what}: expected 3 numbers, got {value!r}') from None
    if len(items) != 3:
        raise InputDataError(f'{what}: expected 3 numbers, got {len(items)}: {value!r}')
    return tuple(_t1_input.finite_number(v, f'{what}[{i}]') for i, v in enumerate(items))


@lru_cache(maxsize=8)
def _joint_columns(channels):
    index = {name: i for i, name in enumerate(channels)}
    missing = [n for n in JOINT_POSITION_CHANNELS + JOINT_VELOCITY_CHANNELS if n not in index]
    if missing:
        raise InputDataError(f'LoopSense.from_row: output channels missing: {missing}')
    return (np.array([index[n] for n in JOINT_POSITION_CHANNELS], dtype=np.intp),
            np.array([index[n] for n in JOINT_VELOCITY_CHANNELS], dtype=np.intp))


@dataclass(frozen=True)
class LoopSense:
    """What a loop participant sees at sample t_k (what the dynamics node publishes).

    Attributes
    ----------
    t_s : float
        Sample time, s.
    t1_pos, t1_vel, t1_acc : tuple of 3 float
        The T1 sample at t_s, displacement layout ``(x_m, z_m, pitch_rad)`` from the
        initial pose (T1Samples, Stepper.advance), and its first and second derivatives
        (m/s, rad/s; m/s^2, rad/s^2). With ``SeatRideMotion`` ``t1_acc[0]`` is the seat's
        x-acceleration (+X forward).
    joint_positions, joint_velocities : tuple of 9 float
        /enm2d/joint_states order (outputs.JOINT_POSITION_CHANNELS): the 8 joint rotations
        bottom to top (rad, flexion positive) and the C1-Ca slide extension (m); their
        rates (rad/s, m/s).
    """

    t_s: float
    t1_pos: tuple
    t1_vel: tuple
    t1_acc: tuple
    joint_positions: tuple
    joint_velocities: tuple

    @classmethod
    def from_row(cls, t_s, t1_pos, t1_vel, t1_acc, row, channels):
        """Build from the T1 sample at ``t_s`` and a Stepper row with its channel names."""
        pos_cols, vel_cols = _joint_columns(tuple(channels))
        row = np.asarray(row, dtype=float)

        def floats(values):
            return tuple(np.asarray(values, dtype=float).tolist())

        return cls(t_s=float(t_s), t1_pos=floats(t1_pos), t1_vel=floats(t1_vel),
                   t1_acc=floats(t1_acc), joint_positions=tuple(row.take(pos_cols).tolist()),
                   joint_velocities=tuple(row.take(vel_cols).tolist()))


@dataclass(frozen=True)
class LoopInput:
    """A participant's input for [t_k, t_(k+1)], held over the interval.

    Attributes
    ----------
    head_wrench : tuple of 3 float
        ``(fx_n, fz_n, my_nm)`` at the head CG, global axes (moment about +Y), as
        /enm2d/head_external_wrench and ``Stepper.advance(head_wrench=...)``.
    restraint_pose : tuple of 3 float
        ``(dx_m, dz_m, pitch_rad)``: the head restraint's offset forward and up and its
        rotation about +Y (conventions.py's sign) from its design position, in the seat
        frame (``Stepper.set_restraint_pose``).

    Raises
    ------
    InputDataError
        A field that is not 3 finite numbers (named).
    """

    head_wrench: tuple = (0.0, 0.0, 0.0)
    restraint_pose: tuple = (0.0, 0.0, 0.0)

    def __post_init__(self):
        for name in ('head_wrench', 'restraint_pose'):
            object.__setattr__(self, name, _triple(getattr(self, name), f'LoopInput.{name}'))


def wire_pose(restraint_pose):
    """Return a restraint pose as the dynamics node decodes it from its PoseStamped.

    The position passes as it is (float64 fields); the pitch passes through the
    quaternion about +Y (conventions.pitch_to_quaternion / quaternion_to_pitch).
    """
    dx, dz, pitch = restraint_pose
    return dx, dz, quaternion_to_pitch(*pitch_to_quaternion(pitch))


def _check_controller(controller):
    if not callable(controller):
        raise InputDataError('controller: expected a callable controller(sense) -> '
                             f'LoopInput, got {type(controller).__name__}')


def _answer(controller, sense):
    inp = controller(sense)
    if not isinstance(inp, LoopInput):
        raise InputDataError(f'controller at t = {sense.t_s!r} s: expected a LoopInput, got '
                             f'{type(inp).__name__}')
    return inp


@dataclass(frozen=True)
class ClosedLoopResult:
    """The output of :func:`simulate_closed_loop`.

    Attributes
    ----------
    result : SimulationResult
        One row per T1 sample (``t_s`` = the sample times), the channels of ``simulate``;
        ``input_wrench`` and ``input_restraint_pose`` hold the controller's answers (row k
        applied over [t_k, t_(k+1)]; the last row answered at t_(n-1), never applied);
        ``result.to_csv`` writes the restraint pose columns after the channels.
    inputs : ndarray, shape (n, 6)
        Every LoopInput in sample order, columns :attr:`input_columns`; the restraint pose
        as the controller gave it (before :func:`wire_pose`).
    input_columns : tuple of str
        :data:`INPUT_COLUMNS`.
    """

    result: object
    inputs: np.ndarray
    input_columns: tuple = INPUT_COLUMNS

    def input(self, name):
        """Column ``name`` of :attr:`inputs` (e.g. ``'restraint_dx_m'``) as an array."""
        try:
            return self.inputs[:, self.input_columns.index(name)]
        except ValueError:
            raise KeyError(f'no loop input column {name!r}') from None


def run_loop(stepper, t_s, samples, controller):
    """Run the loop over a Stepper and a sample table; return (rows, inputs) arrays.

    ``t_s`` (n,) and ``samples`` (n, 9: position, velocity, acceleration of x, z, pitch)
    are the T1 samples; ``stepper`` a :class:`~enm2d_ros.core.simulate.Stepper` (its
    restraint is set to the design pose first). The exact sequence of calls is the module
    docstring's.
    """
    _check_controller(controller)
    n = t_s.shape[0]
    reset = getattr(controller, 'reset', None)
    if callable(reset):
        reset()
    channels = stepper.channels
    stepper.set_restraint_pose(0.0, 0.0, 0.0)
    rows = np.empty((n, len(channels)))
    inputs = np.empty((n, len(INPUT_COLUMNS)))
    rows[0] = stepper.reset(t_s[0], samples[0, :3], samples[0, 3:6], samples[0, 6:])
    for k in range(n):
        s = samples[k]
        inp = _answer(controller, LoopSense.from_row(t_s[k], s[:3], s[3:6], s[6:], rows[k],
                                                     channels))
        inputs[k, :3] = inp.head_wrench
        inputs[k, 3:] = inp.restraint_pose
        if k < n - 1:
            stepper.set_restraint_pose(*wire_pose(inp.restraint_pose))
            nxt = samples[k + 1]
            rows[k + 1] = stepper.advance(t_s[k + 1], nxt[:3], nxt[3:6], nxt[6:],
                                          head_wrench=inp.head_wrench)
    return rows, inputs


def sample_table(samples):
    """Return ``(t_s, (n, 9) array)`` of a T1Samples table (at least two samples)."""
    if not isinstance(samples, T1Samples):
        raise InputDataError('simulate_closed_loop: samples must be T1Samples, got '
                             f'{type(samples).__name__}')
    if len(samples) < 2:
        raise InputDataError('simulate_closed_loop: needs at least two T1 samples')
    return (np.array(samples.t_s), np.concatenate([samples.pos, samples.vel, samples.acc],
                                                  axis=1))


def output_samples(t1_motion, t_end_s, dt_out_s):
    """Return ``t1_motion`` sampled at the output times of :func:`simulate` (T1Samples).

    The times ``0, dt_out_s, ..., t_end_s`` (``t_end_s`` always the last), the table
    :func:`simulate_closed_loop` steps over when a sample stream at ``1 / dt_out_s`` drives
    the loop (a design sweep's active-restraint runs, sweep/runner.py).
    """
    return _t1_input.as_motion(t1_motion).sample(_t1_input.output_times(t_end_s, dt_out_s))


def simulate_closed_loop(model, samples, controller, *, dt_max_s=None):
    """Simulate ``model`` driven by T1 samples with a controller in the loop.

    Parameters
    ----------
    model : Model
    samples : T1Samples
        The T1 sample table (what the pulse generator node publishes); the loop steps from
        sample to sample, interpolating each interval by quintic Hermite (the Stepper's and
        ``simulate(..., t1_stepping='samples')``'s rule).
    controller : callable
        ``controller(sense: LoopSense) -> LoopInput``, called at every sample; its
        ``reset()``, if it has one, first.
    dt_max_s : float, optional
        Largest integration step, s (default simulate.DEFAULT_DT_S).

    Returns
    -------
    ClosedLoopResult

    Raises
    ------
    SimulationError
        Blow-up or a joint past its limit, with the time.
    InputDataError
        Bad samples, controller or controller answer (named, with the time).
    ParameterError
        A restraint pose for a model without a restraint.
    """
    t_s, table = sample_table(samples)
    stepper = Stepper(model, dt_max_s=dt_max_s)
    rows, inputs = run_loop(stepper, t_s, table, controller)
    result = SimulationResult(
        model_name=model.name, t_s=t_s, channels=stepper.channels, data=rows, input_t_s=t_s,
        input_samples=table, input_wrench=inputs[:, :3].copy(), dt_s=stepper.dt_max_s,
        motion=f'{len(t_s)} T1 samples, closed loop ({_describe(controller)})',
        t1_stepping='samples', input_restraint_pose=inputs[:, 3:].copy())
    return ClosedLoopResult(result=result, inputs=inputs)


def _describe(controller):
    describe = getattr(controller, 'describe', None)
    if callable(describe):
        return describe()
    return getattr(controller, '__name__', type(controller).__name__)

