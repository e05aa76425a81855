"""Numba kernels of the ENM-2D equations of motion: mass matrix, forces, accelerations, loads.

Coordinates (reduced, minimal): ``q = (theta_c7, ..., theta_c1, theta_c0[, d])``, the
absolute angle of each moving body to the horizontal (conventions.py) and, in the V*B
models, the extension d of the C1-Ca slide. T1 is prescribed: its origin's acceleration
enters as a base acceleration (an inertial force ``-m a_T1`` on every body, added to
gravity), and its angle only through the C7/T1 spring and damper, because C7's joint sits at
T1's origin. Translation of T1 therefore never changes the relative motion (Galilean
invariance holds by construction).

With absolute angles the planar chain has a compact mass matrix. Let ``R_j`` rotate body j's
frame to the global one, ``R'_j = dR_j/dtheta_j``, ``s_j`` the body-fixed vector from body
j's joint to the next joint (for C1 in V*B: ``s_C1 + u d``), ``g_j`` the CG offset. With
``a_j = R'_j s_j`` (lever of body j for every body above it), ``b_j = R'_j (s_j + g_j)``
(lever for its own CG), ``m^+_j`` the mass above body j and ``w_l = m_l b_l + m^+_l a_l``:

    M_kl = a_k . w_l (k < l),   M_kk = I_k + m_k |b_k|^2 + m^+_k |a_k|^2,

and for the slide (unit direction ``c = R_C1 u``): ``M_dd = m_head``, ``M_kd = m_head a_k . c``
(k below the head), ``M_head,d = m_head b_head . c``. The generalized forces are
``Q_k = b_k . F_k + a_k . sum_{j>k} F_j`` with ``F_j = m_j (g - a_T1 - beta_j)`` (beta_j: the
velocity-product part of CG j's acceleration), plus joint torques ``tau_i = -M_i - C_i
theta_dot_i + preload_i`` on the upper body (``-tau_i`` on the lower) and the slide force
``-k_v d - c_v d_dot + preload``. test/test_core_dynamics.py checks M against finite
differences of the forward kinematics.

Force elements (joints, slide, gravity and base field, head wrench, head-restraint contact)
are modules of core/elements; this module is the plant that holds them: it packs the model
(each element packs its own block), sums their forces in :func:`forces` and writes their
output channels in :func:`output_row`, a fixed dispatch over the registered elements
(numba needs static calls; docs/core.md). The packed offsets ``P_*`` and output slots
``S_*`` are generated from the one table of core/layout.py, never numbered by hand. All
kernels are ``cache=True`` and never use fastmath, so that a given input always gives
bit-identical output.
"""

import math

import numpy as np
from numba import njit

from enm2d_ros.core import _kernel_cache, layout
from enm2d_ros.core.chain_linalg import semiseparable_solve, solver_position
from enm2d_ros.core.conventions import model_to_sae_upper_neck
from enm2d_ros.core.elements import contact, energy, gravity, head_wrench, joints, slide
from enm2d_ros.core.elements.chain import (
    P_CG0X,
    P_CG0Z,
    P_GX,
    P_GZ,
    P_INERTIA,
    P_MABOVE,
    P_MASS,
    P_N,
    P_SAE,
    P_SX,
    P_SZ,
    P_T1TH0,
    P_T1X0,
    P_T1Z0,
    P_TH0,
    S_BODY_ANGLE,
    S_BODY_RATE,
    S_BODY_X,
    S_BODY_Z,
    S_CG_ARES,
    S_CG_AX,
    S_CG_AX_HEAD,
    S_CG_AZ,
    S_CG_AZ_HEAD,
    S_CG_DX_REL,
    S_CG_DZ_REL,
    S_CG_VX,
    S_CG_VX_HEAD,
    S_CG_VZ,
    S_CG_VZ_HEAD,
    S_CG_X,
    S_CG_Z,
    S_HEAD_ACCEL,
    S_HEAD_ANGLE,
    S_HEAD_RATE,
    S_HEAD_ROT_REL,
    S_OC_AX,
    S_OC_AZ,
    S_OC_FX,
    S_OC_FX_SAE,
    S_OC_FZ,
    S_OC_FZ_SAE,
    S_OC_MY,
    S_OC_MY_SAE,
    S_OC_VX,
    S_OC_VZ,
    S_OC_X,
    S_OC_Z,
    S_T1_AX,
    S_T1_AZ,
    S_T1_VX,
    S_T1_VZ,
)
from enm2d_ros.core.elements.contact import C_ACTIVE, C_FX, C_FZ, C_MY, CROW
from enm2d_ros.core.elements.gravity import P_EG0, P_GRAVITY
from enm2d_ros.core.elements.joints import (  # noqa: F401 (re-exported kernel API)
    P_C,
    P_JOINT_LIMIT,
    P_PRE,
    joint_rotation,
    spring_energy,
    spring_moment,
)
from enm2d_ros.core.elements.sizes import C1, GEO_COLS, GEO_ROWS, HEAD, NB, NQ_MAX
from enm2d_ros.core.elements.slide import (  # noqa: F401 (re-exported kernel API)
    P_CV,
    P_KV,
    P_PRE_SLIDE,
    P_SLIDE_LIMIT,
    P_UX,
    P_UZ,
)
from enm2d_ros.core.geometry import body_fixed_offsets
from enm2d_ros.core.outputs import N_CHANNELS, TIME_SLOT

# ----------------------------------------------------------------- packed model layout
P_SIZE = layout.param_size()       # generated from the element table (core/layout.py)
STATE_SIZE = 2 * NQ_MAX + layout.state_size()   # q, v and the elements' carried states
GEO_SHAPE = (GEO_ROWS, GEO_COLS)
ROW_SIZE = N_CHANNELS  # output_row writes every channel of outputs.CHANNELS by its slot

# status codes returned by the kernels (0 = fine)
STATUS_OK = 0
STATUS_NONFINITE = 1
STATUS_SLIDE_LIMIT = 2
STATUS_JOINT_LIMIT = 10   # + joint index 0..7 (c7_t1..c0_c1)

_PACKERS = (joints.pack, slide.pack, gravity.pack, head_wrench.pack, energy.pack)


def pack_model(model):
    """Pack a :class:`~enm2d_ros.core.parameters.Model` into the kernels' flat float array.

    The chain block first, then every element's ``pack``; the contact last, because it is
    placed relative to the initial head pose. The static-equilibrium preload
    (``options.preload``) is computed at the end: constant joint moments and slide force
    equal to the gravity load at the initial pose.

    Returns
    -------
    ndarray, shape (P_SIZE,)
    """
    par = np.zeros(P_SIZE)
    par[P_N] = 9.0 if model.has_slide else 8.0
    for packer in _PACKERS:
        packer(model, par)
    par[P_T1X0], par[P_T1Z0] = model.t1_origin_m
    par[P_T1TH0] = model.bodies[0].angle_rad
    offsets = body_fixed_offsets(model)
    moving = model.bodies[1:]
    above = 0.0
    for j in range(NB - 1, -1, -1):
        body = moving[j]
        par[P_MASS + j] = body.mass_kg
        par[P_INERTIA + j] = body.iyy_kgm2
        par[P_SX + j], par[P_SZ + j] = offsets[j]
        par[P_GX + j], par[P_GZ + j] = body.cg_m
        par[P_TH0 + j] = body.angle_rad
        par[P_MABOVE + j] = above
        above += body.mass_kg
    par[P_SAE:P_SAE + 3] = _SAE_SIGNS_LIST
    q0 = initial_coordinates(par)
    origin = np.zeros((NB + 1, 2))
    cg = np.zeros((NB + 1, 2))
    forward_kinematics(par, q0, par[P_T1X0], par[P_T1Z0], origin, cg)
    par[P_CG0X], par[P_CG0Z] = cg[NB]
    par[P_EG0] = par[P_GRAVITY] * float(np.dot(par[P_MASS:P_MASS + NB], cg[1:, 1]))
    contact.pack(model, par)
    if model.options.preload:
        _set_preload(par, q0)
    return par


def _sae_signs():
    """Read the (diagonal) model -> SAE J211 mapping off conventions.model_to_sae_upper_neck."""
    eye = np.eye(3)
    mapped = np.array([model_to_sae_upper_neck(*eye[i]) for i in range(3)])
    if not np.array_equal(np.abs(mapped), eye):
        raise RuntimeError('conventions.model_to_sae_upper_neck is no longer a sign map; '
                           'update dynamics.output_row')
    return np.diag(mapped).copy()


_SAE_SIGNS_LIST = [float(v) for v in _sae_signs()]


def _set_preload(par, q0):
    """Set joint/slide preloads so that Q(q0, 0) = 0 under gravity (no base motion)."""
    n = int(par[P_N])
    mass = np.zeros((NQ_MAX, NQ_MAX))
    force = np.zeros(NQ_MAX)
    y = np.zeros(2 * NQ_MAX)
    y[:NQ_MAX] = q0
    assemble(par, y, par[P_T1TH0], 0.0, 0.0, -par[P_GRAVITY], 0.0, 0.0, 0.0,
             mass, force, np.zeros(GEO_SHAPE))
    tau = 0.0
    for k in range(NB - 1, -1, -1):
        tau = tau - force[k]
        par[P_PRE + k] = tau
    if n == 9:
        par[P_PRE_SLIDE] = -force[8]


@njit(cache=True)
def initial_coordinates(par):
    """Generalized coordinates of the initial pose (body angles of Table 1, slide at 0)."""
    q = np.zeros(NQ_MAX)
    for j in range(NB):
        q[j] = par[P_TH0 + j]
    return q


@njit(cache=True, _nrt=False)
def body_vectors(par, q, geo):
    """Fill geo[j] with cos, sin, a(2), b(2), R s_hat(2), R(s+g)(2), R s(2) for each body."""
    n = int(par[P_N])
    for j in range(NB):
        c = math.cos(q[j])
        s = math.sin(q[j])
        sx = par[P_SX + j]
        sz = par[P_SZ + j]
        gx = sx + par[P_GX + j]
        gz = sz + par[P_GZ + j]
        hx = sx
        hz = sz
        if j == C1 and n == 9:
            hx += par[P_UX] * q[8]
            hz += par[P_UZ] * q[8]
        geo[j, 0] = c
        geo[j, 1] = s
        rhx = hx * c + hz * s
        rhz = -hx * s + hz * c
        rgx = gx * c + gz * s
        rgz = -gx * s + gz * c
        geo[j, 2] = rhz         # a = R' s_hat = perp(R s_hat), perp(X, Z) = (Z, -X)
        geo[j, 3] = -rhx
        geo[j, 4] = rgz         # b = R' (s + g)
        geo[j, 5] = -rgx
        geo[j, 6] = rhx
        geo[j, 7] = rhz
        geo[j, 8] = rgx
        geo[j, 9] = rgz
        geo[j, 10] = sx * c + sz * s
        geo[j, 11] = -sx * s + sz * c


@njit(cache=True, _nrt=False)
def _slide_direction(par, geo):
    """Global slide direction c = R_C1 u and its derivative R'_C1 u."""
    c = geo[C1, 0]
    s = geo[C1, 1]
    ux = par[P_UX]
    uz = par[P_UZ]
    cx = ux * c + uz * s
    cz = -ux * s + uz * c
    return cx, cz, cz, -cx


@njit(cache=True, _nrt=False)
def assemble(par, y, th_t1, om_t1, gx, gz, fx, fz, my, mass, force, geo):
    """Mass matrix and generalized forces at one state.

    Parameters
    ----------
    par : ndarray
        Packed model.
    y : ndarray, shape (18,)
        State: generalized coordinates (rad, m) in y[:9], rates (rad/s, m/s) in y[9:].
    th_t1, om_t1 : float
        T1's absolute angle (rad) and angular rate (rad/s).
    gx, gz : float
        Effective field ``gravity - a_T1`` (m/s^2, global frame).
    fx, fz, my : float
        External force (N) at the head CG and moment (N*m) about +Y, global frame.
    mass : ndarray, shape (9, 9)
        Output: mass matrix (the n x n upper-left block is written).
    force : ndarray, shape (9,)
        Output: generalized forces.
    geo : ndarray, shape GEO_SHAPE
        Output: body vectors, body forces F_j and the elements' scratch (reused by the
        caller).
    """
    body_vectors(par, y, geo)
    _dense_mass(par, geo, mass)
    forces(par, y, th_t1, om_t1, gx, gz, fx, fz, my, force, geo)


@njit(cache=True, _nrt=False)
def _dense_mass(par, geo, mass):
    """Write the mass matrix from the body vectors (formula in the module docstring)."""
    n = int(par[P_N])
    for k in range(NB):
        mk = par[P_MASS + k]
        above = par[P_MABOVE + k]
        ax = geo[k, 2]
        az = geo[k, 3]
        bx = geo[k, 4]
        bz = geo[k, 5]
        mass[k, k] = (par[P_INERTIA + k] + mk * (bx * bx + bz * bz)
                      + above * (ax * ax + az * az))
        wx = mk * bx + above * ax
        wz = mk * bz + above * az
        for i in range(k):
            value = geo[i, 2] * wx + geo[i, 3] * wz
            mass[i, k] = value
            mass[k, i] = value
    if n == 9:
        mh = par[P_MASS + HEAD]
        cx, cz, _dcx, _dcz = _slide_direction(par, geo)
        for k in range(HEAD):
            value = mh * (geo[k, 2] * cx + geo[k, 3] * cz)
            mass[k, 8] = value
            mass[8, k] = value
        value = mh * (geo[HEAD, 4] * cx + geo[HEAD, 5] * cz)
        mass[HEAD, 8] = value
        mass[8, HEAD] = value
        mass[8, 8] = mh


@njit(cache=True, _nrt=False)
def forces(par, y, th_t1, om_t1, gx, gz, fx, fz, my, force, geo):
    """Generalized forces of every element at one state (body vectors given).

    The fixed dispatch over the registered elements (core/layout.py): the contact is
    evaluated first (its force on the head joins the chain's body forces), then the chain's
    applied and velocity-product forces (gravity and base field ``gx, gz``, the head
    wrench, the contact), the joints and the slide. Also stores each joint's spring tangent
    stiffness in ``geo[i, 14]`` (N*m/rad) and the contact's Jacobians and stiffness
    (elements/contact.py), for the integrator's W-matrix.
    """
    n = int(par[P_N])
    cx = 0.0
    cz = 0.0
    dcx = 0.0
    dcz = 0.0
    if n == 9:
        cx, cz, dcx, dcz = _slide_direction(par, geo)
    contact.evaluate(par, y, th_t1, om_t1, n, geo)
    _generalized_forces(par, y, gx, gz, fx, fz, my, force, geo, cx, cz, dcx, dcz, n)
    joints.add_forces(par, y, th_t1, om_t1, force, geo)
    slide.add_forces(par, y, n, force)


@njit(cache=True, _nrt=False)
def generators(par, geo, gen):
    """Write the generators of M: a diagonal plus a symmetric rank-2 semiseparable part.

    In the order (c7, ..., c1[, slide], head), ``M_kl = a_k . w_l`` for k < l and
    ``M_kk = D_k``; gen[p] = (a_x, a_z, w_x, w_z, D). (The slide sits before the head so
    that its coupling to the head, ``m_h c . b_h``, fits the pattern with ``a = c``.)
    """
    n = int(par[P_N])
    for k in range(HEAD):
        mk = par[P_MASS + k]
        above = par[P_MABOVE + k]
        ax = geo[k, 2]
        az = geo[k, 3]
        bx = geo[k, 4]
        bz = geo[k, 5]
        gen[k, 0] = ax
        gen[k, 1] = az
        gen[k, 2] = mk * bx + above * ax
        gen[k, 3] = mk * bz + above * az
        gen[k, 4] = par[P_INERTIA + k] + mk * (bx * bx + bz * bz) + above * (ax * ax + az * az)
    mh = par[P_MASS + HEAD]
    last = n - 1
    if n == 9:
        cx, cz, _dcx, _dcz = _slide_direction(par, geo)
        gen[HEAD, 0] = cx
        gen[HEAD, 1] = cz
        gen[HEAD, 2] = mh * cx
        gen[HEAD, 3] = mh * cz
        gen[HEAD, 4] = mh
    bx = geo[HEAD, 4]
    bz = geo[HEAD, 5]
    gen[last, 0] = 0.0
    gen[last, 1] = 0.0
    gen[last, 2] = mh * bx
    gen[last, 3] = mh * bz
    gen[last, 4] = par[P_INERTIA + HEAD] + mh * (bx * bx + bz * bz)


@njit(cache=True, _nrt=False)
def _generalized_forces(par, y, gx, gz, fx, fz, my, force, geo, cx, cz, dcx, dcz, n):
    """Q_k = b_k . F_k + a_k . sum_{j>k} F_j (+ slide, + head moment); F_j kept in geo.

    The head's F and moment include the external wrench and, in contact, the restraint's
    force (left in ``geo[CROW]`` by contact.evaluate).
    """
    bjx = 0.0
    bjz = 0.0
    for j in range(NB):
        w2 = y[NQ_MAX + j] * y[NQ_MAX + j]
        bcx = bjx - geo[j, 8] * w2
        bcz = bjz - geo[j, 9] * w2
        mj = par[P_MASS + j]
        geo[j, 12] = mj * (gx - bcx)
        geo[j, 13] = mj * (gz - bcz)
        bjx = bjx - geo[j, 6] * w2
        bjz = bjz - geo[j, 7] * w2
        if j == C1 and n == 9:
            bjx += 2.0 * y[NQ_MAX + 8] * y[NQ_MAX + j] * dcx
            bjz += 2.0 * y[NQ_MAX + 8] * y[NQ_MAX + j] * dcz
    geo[HEAD, 12] += fx
    geo[HEAD, 13] += fz
    active = geo[CROW, C_ACTIVE] != 0.0
    if active:
        geo[HEAD, 12] += geo[CROW, C_FX]
        geo[HEAD, 13] += geo[CROW, C_FZ]
    sx = 0.0
    sz = 0.0
    for k in range(NB - 1, -1, -1):
        force[k] = (geo[k, 4] * geo[k, 12] + geo[k, 5] * geo[k, 13]
                    + geo[k, 2] * sx + geo[k, 3] * sz)
        sx += geo[k, 12]
        sz += geo[k, 13]
    force[HEAD] += my
    if active:
        force[HEAD] += geo[CROW, C_MY]
    if n == 9:
        force[8] = cx * geo[HEAD, 12] + cz * geo[HEAD, 13]


@njit(cache=True)
def forward_kinematics(par, q, t1x, t1z, origin, cg):
    """Positions of every body's origin and CG, global frame.

    Parameters
    ----------
    par : ndarray
        Packed model.
    q : ndarray
        Generalized coordinates.
    t1x, t1z : float
        Absolute position of T1's origin, m.
    origin, cg : ndarray, shape (9, 2)
        Output: O_i and CG of t1, c7, ..., c0 (T1's CG is taken at its origin), m.

    Returns
    -------
    ocx, ocz : float
        The occipital point OC (the head's joint), m.
    """
    geo = np.empty(GEO_SHAPE)
    body_vectors(par, q, geo)
    jx = t1x
    jz = t1z
    origin[0, 0] = jx
    origin[0, 1] = jz
    cg[0, 0] = jx
    cg[0, 1] = jz
    for j in range(NB):
        origin[j + 1, 0] = jx + geo[j, 10]
        origin[j + 1, 1] = jz + geo[j, 11]
        cg[j + 1, 0] = jx + geo[j, 8]
        cg[j + 1, 1] = jz + geo[j, 9]
        if j < HEAD:
            jx += geo[j, 6]
            jz += geo[j, 7]
    return jx, jz


@njit(cache=True, _nrt=False)
def accelerations(par, y, th_t1, om_t1, gx, gz, fx, fz, my, mass, force, geo, qdd):
    """Generalized accelerations ``qdd = M^-1 Q`` at one state (arguments of :func:`assemble`).

    M is never formed: its generators and O(n) factor go to ``mass``
    (chain_linalg.semiseparable_solve). Returns False if M is not positive
    definite or not finite.
    """
    n = int(par[P_N])
    body_vectors(par, y, geo)
    forces(par, y, th_t1, om_t1, gx, gz, fx, fz, my, force, geo)
    generators(par, geo, mass)
    for k in range(n):
        qdd[solver_position(k, n)] = force[k]
    if not semiseparable_solve(mass, qdd, n):
        return False
    if n == 9:
        slide = qdd[HEAD]
        qdd[HEAD] = qdd[8]
        qdd[8] = slide
    return True


@njit(cache=True)
def mass_matrix(par, q):
    """Return the n x n mass matrix M(q) (kg*m^2, kg*m, kg) as a new array."""
    n = int(par[P_N])
    mass = np.zeros((NQ_MAX, NQ_MAX))
    force = np.zeros(NQ_MAX)
    geo = np.zeros(GEO_SHAPE)
    y = np.zeros(2 * NQ_MAX)
    y[:n] = q[:n]
    assemble(par, y, par[P_T1TH0], 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, mass, force, geo)
    return mass[:n, :n].copy()


@njit(cache=True)
def generalized_forces(par, q, v, th_t1, om_t1, gx, gz, fx, fz, my):
    """Return the generalized forces Q(q, v, t) (N*m per rad, N per m) as a new array."""
    n = int(par[P_N])
    mass = np.zeros((NQ_MAX, NQ_MAX))
    force = np.zeros(NQ_MAX)
    geo = np.zeros(GEO_SHAPE)
    y = np.zeros(2 * NQ_MAX)
    y[:n] = q[:n]
    y[NQ_MAX:NQ_MAX + n] = v[:n]
    assemble(par, y, th_t1, om_t1, gx, gz, fx, fz, my, mass, force, geo)
    return force[:n].copy()


@njit(cache=True, _nrt=False)
def output_row(par, t_s, y, t1, wrench, row, mass, force, geo, qdd, with_dynamics=True):
    """Write one row of output channels (each at its slot of outputs.CHANNELS) for a state.

    Parameters
    ----------
    par : ndarray
        Packed model.
    t_s : float
        Time, s.
    y : ndarray, shape (STATE_SIZE,)
        State: coordinates in y[:9], rates in y[9:18], the elements' carried states after.
    t1 : ndarray, shape (9,)
        T1 sample: displacement (x, z, pitch), velocity, acceleration (T1_CHANNELS order).
    wrench : ndarray, shape (3,)
        External head wrench (fx, fz, my), global frame, N and N*m.
    row : ndarray, shape (ROW_SIZE,)
        Output.
    mass, force, geo, qdd : ndarray
        Scratch.
    with_dynamics : bool
        False: skip the acceleration solve; the channels of outputs.DYNAMIC_CHANNELS are
        then NaN (for batch runs that ask only for kinematic channels).

    Returns
    -------
    bool
        False if the mass matrix is not positive definite at this state.
    """
    n = int(par[P_N])
    th_t1 = par[P_T1TH0] + t1[2]
    om_t1 = t1[5]
    fx = wrench[0]
    fz = wrench[1]
    my = wrench[2]
    gx, gz = gravity.effective_field(par, t1[6], t1[7])
    if with_dynamics:
        if not accelerations(par, y, th_t1, om_t1, gx, gz, fx, fz, my,
                             mass, force, geo, qdd):
            return False
    else:
        body_vectors(par, y, geo)
        contact.evaluate(par, y, th_t1, om_t1, n, geo)
        for k in range(NQ_MAX):
            qdd[k] = np.nan
    row[TIME_SLOT] = t_s
    espring = joints.write_outputs(par, y, th_t1, om_t1, row)
    espring += slide.write_outputs(par, y, n, row)
    ekin, egrav = _chain_outputs(par, y, t1, th_t1, om_t1, fx, fz, my, qdd, geo, n, row)
    head_wrench.write_outputs(fx, fz, my, row)
    energy.write_outputs(ekin, espring, egrav - par[P_EG0], row)
    contact.write_outputs(par, geo, par[P_T1X0] + t1[0], par[P_T1Z0] + t1[1], row)
    return True


@njit(cache=True, _nrt=False, inline='always')
def _chain_outputs(par, y, t1, th_t1, om_t1, fx, fz, my, qdd, geo, n, row):
    """Write the chain's channels (poses, head, OC load and kinematics, T1).

    The OC load is Newton-Euler on the head with the computed accelerations, the external
    wrench and, in contact, the restraint's force. Returns (kinetic energy, gravity
    potential), J. Inlined into :func:`output_row` (numba IR), like joints.write_outputs:
    as calls they cost every output row their argument passing.
    """
    gravity_mps2 = par[P_GRAVITY]
    dd = y[NQ_MAX + 8] if n == 9 else 0.0
    ddd = qdd[8] if n == 9 else 0.0
    # chain: positions, velocities, accelerations of joints and CGs
    cx = 0.0
    cz = 0.0
    dcx = 0.0
    dcz = 0.0
    if n == 9:
        cx, cz, dcx, dcz = _slide_direction(par, geo)
    jx = par[P_T1X0] + t1[0]
    jz = par[P_T1Z0] + t1[1]
    jvx = t1[3]
    jvz = t1[4]
    jax = t1[6]
    jaz = t1[7]
    row[S_BODY_ANGLE[0]] = th_t1
    row[S_BODY_RATE[0]] = om_t1
    row[S_BODY_X[0]] = jx
    row[S_BODY_Z[0]] = jz
    t1x = jx
    t1z = jz
    ekin = 0.0
    egrav = 0.0
    cgx = cgz = cgvx = cgvz = cgax = cgaz = 0.0
    for j in range(NB):
        w = y[NQ_MAX + j]
        w2 = w * w
        al = qdd[j]
        row[S_BODY_ANGLE[j + 1]] = y[j]
        row[S_BODY_RATE[j + 1]] = w
        row[S_BODY_X[j + 1]] = jx + geo[j, 10]
        row[S_BODY_Z[j + 1]] = jz + geo[j, 11]
        cgx = jx + geo[j, 8]
        cgz = jz + geo[j, 9]
        cgvx = jvx + geo[j, 4] * w
        cgvz = jvz + geo[j, 5] * w
        cgax = jax + geo[j, 4] * al - geo[j, 8] * w2
        cgaz = jaz + geo[j, 5] * al - geo[j, 9] * w2
        mj = par[P_MASS + j]
        ekin += 0.5 * (mj * (cgvx * cgvx + cgvz * cgvz) + par[P_INERTIA + j] * w2)
        egrav += mj * gravity_mps2 * cgz
        if j < HEAD:
            jx += geo[j, 6]
            jz += geo[j, 7]
            jvx += geo[j, 2] * w
            jvz += geo[j, 3] * w
            jax += geo[j, 2] * al - geo[j, 6] * w2
            jaz += geo[j, 3] * al - geo[j, 7] * w2
            if j == C1 and n == 9:
                jvx += cx * dd
                jvz += cz * dd
                jax += cx * ddd + 2.0 * dd * w * dcx
                jaz += cz * ddd + 2.0 * dd * w * dcz
    th = y[HEAD]
    c = math.cos(th)
    s = math.sin(th)
    row[S_CG_X] = cgx
    row[S_CG_Z] = cgz
    row[S_CG_VX] = cgvx
    row[S_CG_VZ] = cgvz
    row[S_CG_AX] = cgax
    row[S_CG_AZ] = cgaz
    row[S_CG_AX_HEAD] = cgax * c - cgaz * s
    row[S_CG_AZ_HEAD] = cgax * s + cgaz * c
    row[S_CG_ARES] = math.sqrt(cgax * cgax + cgaz * cgaz)
    row[S_CG_VX_HEAD] = cgvx * c - cgvz * s
    row[S_CG_VZ_HEAD] = cgvx * s + cgvz * c
    row[S_HEAD_ANGLE] = th
    row[S_HEAD_RATE] = y[NQ_MAX + HEAD]
    row[S_HEAD_ACCEL] = qdd[HEAD]
    row[S_HEAD_ROT_REL] = (th - th_t1) - (par[P_TH0 + HEAD] - par[P_T1TH0])
    row[S_CG_DX_REL] = (cgx - t1x) - (par[P_CG0X] - par[P_T1X0])
    row[S_CG_DZ_REL] = (cgz - t1z) - (par[P_CG0Z] - par[P_T1Z0])
    # Newton-Euler on the head: the load of the body below on the head at OC
    mh = par[P_MASS + HEAD]
    ocfx = mh * cgax - fx
    ocfz = mh * (cgaz + gravity_mps2) - fz
    rx = jx - cgx
    rz = jz - cgz
    ocmy = par[P_INERTIA + HEAD] * qdd[HEAD] - (rz * ocfx - rx * ocfz) - my
    if geo[CROW, C_ACTIVE] != 0.0:
        # the restraint's force is applied to the head too: take it out of the OC load
        cfx = geo[CROW, C_FX]
        cfz = geo[CROW, C_FZ]
        ocfx = ocfx - cfx
        ocfz = ocfz - cfz
        ocmy = (par[P_INERTIA + HEAD] * qdd[HEAD] - (rz * ocfx - rx * ocfz) - my
                - geo[CROW, C_MY])
    hfx = ocfx * c - ocfz * s
    hfz = ocfx * s + ocfz * c
    row[S_OC_FX] = hfx
    row[S_OC_FZ] = hfz
    row[S_OC_MY] = ocmy
    row[S_OC_FX_SAE] = par[P_SAE] * hfx       # SAE J211: signs from conventions, see pack_model
    row[S_OC_FZ_SAE] = par[P_SAE + 1] * hfz
    row[S_OC_MY_SAE] = par[P_SAE + 2] * ocmy
    row[S_OC_X] = jx
    row[S_OC_Z] = jz
    row[S_OC_VX] = jvx
    row[S_OC_VZ] = jvz
    row[S_OC_AX] = jax
    row[S_OC_AZ] = jaz
    row[S_T1_VX] = t1[3]
    row[S_T1_VZ] = t1[4]
    row[S_T1_AX] = t1[6]
    row[S_T1_AZ] = t1[7]
    return ekin, egrav


_kernel_cache.guard(globals())
