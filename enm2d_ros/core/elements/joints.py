"""The eight joint springs and dampers: ``M = A (exp(B theta) - 1)`` and ``C theta_dot``.

Joint i (``c7_t1`` ... ``c0_c1``) carries moving body i on the one below it (T1 for i = 0).
The torque on the upper body is ``-M - C theta_dot + preload``, equal and opposite on the
lower body; theta is the rotation from the initial pose in the spring angle unit of
``ModelOptions.spring_angle_unit`` (``angle_factor`` per rad).
"""

import math

from numba import njit

from enm2d_ros.core import layout
from enm2d_ros.core.conventions import DEG_PER_RAD
from enm2d_ros.core.elements.sizes import NQ_MAX
from enm2d_ros.core.layout import Channel, ElementSpec, Param
from enm2d_ros.core.parameters import JOINT_KEYS, JOINT_PAPER_NAMES

NJ = len(JOINT_KEYS)


def _channels():
    rows = []
    for key in JOINT_KEYS:
        paper = JOINT_PAPER_NAMES[key]
        rows += [
            Channel(f'joint_{key}_rot_rad', 'rad',
                    f'{paper} rotation from the initial pose (flexion +)'),
            Channel(f'joint_{key}_rate_radps', 'rad/s', f'{paper} rotation rate'),
            Channel(f'joint_{key}_spring_nm', 'N*m',
                    f'{paper} spring moment M = A (exp(B theta) - 1) (sign of the rotation)'),
            Channel(f'joint_{key}_damper_nm', 'N*m', f'{paper} damper moment C theta_dot'),
            Channel(f'joint_{key}_moment_nm', 'N*m',
                    f'{paper} total moment on the upper body: -spring - damper + preload'),
        ]
    return tuple(rows)


SPEC = ElementSpec(
    name='joints',
    params=(
        Param('angle_factor', 1, "spring exponent unit per rad: 1 ('rad') or 180/pi ('deg')"),
        Param('limit_rad', 1, 'joint rotation that stops a run, rad'),
        Param('phi0', NJ, 'initial relative joint angles (upper - lower), rad'),
        Param('a1', NJ, 'extension branch A1, N*m'),
        Param('b1', NJ, 'extension branch B1, per angle unit'),
        Param('a2', NJ, 'flexion branch A2, N*m'),
        Param('b2', NJ, 'flexion branch B2, per angle unit'),
        Param('c', NJ, 'damping C, N*m*s/rad'),
        Param('pre', NJ, 'preload moment on the upper body, N*m'),
    ),
    channels=_channels())

P_ANGLE_FACTOR = layout.param(SPEC, 'angle_factor')
P_JOINT_LIMIT = layout.param(SPEC, 'limit_rad')
P_PHI0 = layout.param(SPEC, 'phi0')
P_A1 = layout.param(SPEC, 'a1')
P_B1 = layout.param(SPEC, 'b1')
P_A2 = layout.param(SPEC, 'a2')
P_B2 = layout.param(SPEC, 'b2')
P_C = layout.param(SPEC, 'c')
P_PRE = layout.param(SPEC, 'pre')

S_ROT = layout.slots(SPEC, [f'joint_{k}_rot_rad' for k in JOINT_KEYS])
S_RATE = layout.slots(SPEC, [f'joint_{k}_rate_radps' for k in JOINT_KEYS])
S_SPRING = layout.slots(SPEC, [f'joint_{k}_spring_nm' for k in JOINT_KEYS])
S_DAMPER = layout.slots(SPEC, [f'joint_{k}_damper_nm' for k in JOINT_KEYS])
S_MOMENT = layout.slots(SPEC, [f'joint_{k}_moment_nm' for k in JOINT_KEYS])


def pack(model, par):
    """Write the joints' parameters of ``model`` into ``par`` (preloads: dynamics)."""
    opts = model.options
    par[P_ANGLE_FACTOR] = 1.0 if opts.spring_angle_unit == 'rad' else DEG_PER_RAD
    par[P_JOINT_LIMIT] = opts.joint_limit_rad
    for j in range(NJ):
        par[P_PHI0 + j] = model.bodies[j + 1].angle_rad - model.bodies[j].angle_rad
    for i, joint in enumerate(model.joints):
        par[P_A1 + i] = joint.a1_nm
        par[P_B1 + i] = joint.b1
        par[P_A2 + i] = joint.a2_nm
        par[P_B2 + i] = joint.b2
        par[P_C + i] = joint.c_nmsprad


@njit(cache=True, _nrt=False, inline='always')
def _spring_branch(par, i, x):
    """Return (A, B) of joint ``i``'s spring at rotation ``x`` (spring angle unit).

    The extension branch (``A1, B1``) for ``x < 0``, the flexion branch (``A2, B2``)
    otherwise; shared by :func:`spring_moment` and :func:`spring_energy`.
    """
    if x < 0.0:
        return par[P_A1 + i], par[P_B1 + i]
    return par[P_A2 + i], par[P_B2 + i]


@njit(cache=True, _nrt=False, inline='always')
def joint_rotation(par, y, th_t1, i):
    """Rotation of joint ``i`` from the initial pose, rad (flexion +).

    The upper body's angle ``y[i]`` minus the lower one's (T1's ``th_t1`` for joint 0)
    minus the joint's initial relative angle.
    """
    lower = th_t1 if i == 0 else y[i - 1]
    return y[i] - lower - par[P_PHI0 + i]


@njit(cache=True, _nrt=False)
def spring_moment(par, i, rot_rad):
    """Spring moment of joint ``i`` and its tangent stiffness.

    Parameters
    ----------
    par : ndarray
        Packed model.
    i : int
        Joint index (0 = c7_t1 ... 7 = c0_c1).
    rot_rad : float
        Joint rotation from the initial pose, rad (flexion +).

    Returns
    -------
    moment_nm : float
        ``M = A (exp(B x) - 1)``, x the rotation in the model's spring angle unit.
    stiffness_nmprad : float
        ``dM/dtheta`` per rad (>= 0).
    """
    factor = par[P_ANGLE_FACTOR]
    x = rot_rad * factor
    a, b = _spring_branch(par, i, x)
    em1 = math.expm1(b * x)
    return a * em1, a * b * (em1 + 1.0) * factor


@njit(cache=True, _nrt=False)
def spring_energy(par, i, rot_rad):
    """Energy stored in joint ``i``'s spring at rotation ``rot_rad`` (J)."""
    factor = par[P_ANGLE_FACTOR]
    x = rot_rad * factor
    a, b = _spring_branch(par, i, x)
    return a * (math.expm1(b * x) / b - x) / factor


@njit(cache=True, _nrt=False, inline='always')
def add_forces(par, y, th_t1, om_t1, force, geo):
    """Add the joint torques to the generalized forces; store each tangent stiffness.

    The spring tangent stiffness of joint i goes to ``geo[i, 14]`` (N*m/rad), read by the
    integrator's W-matrix. Inlined into dynamics.forces (numba IR): as a call it cost the
    hot path its argument passing on every stage.
    """
    for i in range(NJ):
        lower_rate = om_t1 if i == 0 else y[NQ_MAX + i - 1]
        rot = joint_rotation(par, y, th_t1, i)
        rate = y[NQ_MAX + i] - lower_rate
        moment, stiffness = spring_moment(par, i, rot)
        geo[i, 14] = stiffness
        tau = -moment - par[P_C + i] * rate + par[P_PRE + i]
        force[i] += tau
        if i > 0:
            force[i - 1] -= tau


@njit(cache=True, _nrt=False, inline='always')
def write_outputs(par, y, th_t1, om_t1, row):
    """Write the joint channels; return the joints' spring energy (preload included), J."""
    espring = 0.0
    for i in range(NJ):
        lower_rate = om_t1 if i == 0 else y[NQ_MAX + i - 1]
        rot = joint_rotation(par, y, th_t1, i)
        rate = y[NQ_MAX + i] - lower_rate
        moment, _k = spring_moment(par, i, rot)
        damper = par[P_C + i] * rate
        row[S_ROT[i]] = rot
        row[S_RATE[i]] = rate
        row[S_SPRING[i]] = moment
        row[S_DAMPER[i]] = damper
        row[S_MOMENT[i]] = -moment - damper + par[P_PRE + i]
        espring += spring_energy(par, i, rot) - par[P_PRE + i] * rot
    return espring
