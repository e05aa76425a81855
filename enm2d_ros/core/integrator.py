"""The fixed-step stiff integrator: Rosenbrock-W method ROS34PW2, in velocity space.

Why this method
    ENM-2D is stiff: light vertebrae (Iyy = 0.001 kg*m^2) on dampers of 1.8-4.4 N*m*s/rad
    have decay rates of 10^4 1/s and more, so explicit methods are stability-limited near
    0.2 ms. ROS34PW2 (Rang & Angermann, BIT 45, 2005) is a 4-stage, order-3, L-stable,
    stiffly accurate Rosenbrock-W method: it keeps order 3 with *any* approximation of the
    Jacobian, needs one linear factorization per step and no Newton iteration, so its cost
    per step is fixed and small, and the same input always gives the same output.

The linear system
    The state is ``y = (q, v)``, ``q' = v``, ``v' = M(q)^-1 Q(q, v, t)``. The W-matrix uses the
    approximate Jacobian ``[[0, I], [-M0^-1 K, -M0^-1 D]]`` with ``M0 = M(q_n)``, ``D`` the
    constant damping matrix and ``K`` the spring tangent stiffness at the start of the step
    (joint springs coupled through the absolute angles, plus the slide spring). Eliminating
    the position block leaves one symmetric positive definite n x n system in velocity
    space, ``(M0 + h g D + (h g)^2 K) u_v = M0 s_v - h g K s_q``, ``u_q = s_q + h g u_v``
    (g = the method's gamma), factored once per step. Neither M nor W is ever formed: both
    are structured (chain_linalg.py), so every factorization, solve and product is O(n). The
    time derivative of the forcing is not needed by a W-method (it is part of the
    approximate Jacobian).

Input between samples
    T1 motion comes as a table of samples (position, velocity, acceleration of x, z, pitch);
    between two table times T1 is the quintic Hermite interpolant of their samples
    (:func:`hermite5`), the rule of docs/architecture.md. Every stage takes T1 from the table
    piece that contains the stage time (:func:`t1_at`), so a step may span many pieces: the
    step is set by the interval being advanced, not by the sample density. An interval is
    split into ``ceil(length / dt_max)`` equal steps. The same :func:`advance_interval`
    serves ``simulate``, ``simulate_many`` and ``Stepper``; with a two-row table (the
    interval's end samples, what the Stepper passes) it is the per-sample rule, so equal
    inputs give bit-identical states.
"""

import math

import numpy as np
from numba import njit

from enm2d_ros.core import _kernel_cache
from enm2d_ros.core.chain_linalg import (
    quasiseparable_factor,
    quasiseparable_solve,
    semiseparable_matvec,
    solver_position,
)
from enm2d_ros.core.dynamics import (
    GEO_COLS,
    GEO_ROWS,
    NB,
    NQ_MAX,
    P_C,
    P_CV,
    P_GRAVITY,
    P_JOINT_LIMIT,
    P_KV,
    P_N,
    P_SLIDE_LIMIT,
    P_T1TH0,
    STATE_SIZE,
    STATUS_JOINT_LIMIT,
    STATUS_NONFINITE,
    STATUS_OK,
    STATUS_SLIDE_LIMIT,
    accelerations,
    body_vectors,
    forces,
    generators,
    initial_coordinates,
    joint_rotation,
)
from enm2d_ros.core.elements import contact


def _ros34pw2():
    """Return (gamma, A, C, m, alpha) of ROS34PW2 in the transformed form.

    The method in the usual form (Hairer & Wanner IV.7):
    ``(I - h gamma J) k_i = h f(y + sum_j alpha_ij k_j) + h J sum_j gamma_ij k_j``,
    ``y1 = y + sum b_i k_i``. With ``u_i = sum_j Gamma_ij k_j`` (Gamma lower triangular,
    diagonal gamma) the stages become ``(I/(h gamma) - J) u_i = f(y + sum_j a_ij u_j) +
    sum_j (c_ij / h) u_j`` and ``y1 = y + sum m_i u_i`` with ``a = alpha Gamma^-1``,
    ``c = diag(1/gamma) - Gamma^-1``, ``m = b Gamma^-1``.
    """
    g = 0.4358665215084590
    alpha = np.array([
        [0.0, 0.0, 0.0, 0.0],
        [0.8717330430169180, 0.0, 0.0, 0.0],
        [0.8445706001536942, -0.1129906423648418, 0.0, 0.0],
        [0.0, 0.0, 1.0, 0.0]])
    gam = np.array([
        [g, 0.0, 0.0, 0.0],
        [-0.8717330430169180, g, 0.0, 0.0],
        [-0.9033805701304408, 0.05418067238809533, g, 0.0],
        [0.2421238070609535, -1.223250583904515, 0.5452602553351021, g]])
    b = np.array([0.2421238070609535, -1.223250583904515, 1.545260255335102, g])
    inv = np.linalg.inv(gam)
    a = alpha @ inv
    c = np.diag(np.full(4, 1.0 / g)) - inv
    m = b @ inv
    return g, a, c, m, alpha.sum(axis=1), alpha, gam, b


(GAMMA, A_T, C_T, M_T, ALPHA_SUM, ALPHA, GAMMA_TABLE, B_WEIGHTS) = _ros34pw2()
STAGES = 4
NY = 2 * NQ_MAX   # integrated state: q in [0, 9), v in [9, 18); element states follow
CW_ROWS = 5       # contact W update: Jn, Jt (natural order), W^-1 Jn, W^-1 Jt (solver
#                   order), [active, k_n, H11, H12, H21, H22] (see _contact_prepare)


@njit(cache=True, _nrt=False)
def hermite5_dynamics(sa, sb, length_s, s):
    """Evaluate the T1 values the dynamics needs at normalized time ``s`` (quintic Hermite).

    Returns (pitch_rad, pitch_rate_radps, ax_mps2, az_mps2): the same interpolant as
    :func:`hermite5`, evaluated only where the equations of motion use it; at ``s = 0`` the
    start sample itself (bit for bit, as the output row at that time used it).
    """
    if s == 0.0:
        return sa[2], sa[5], sa[6], sa[7]
    s2 = s * s
    s3 = s2 * s
    s4 = s3 * s
    h = length_s
    h2 = h * h
    # pitch: position and rate
    b0 = 1.0 - 10.0 * s3 + 15.0 * s4 - 6.0 * s4 * s
    b1 = s - 6.0 * s3 + 8.0 * s4 - 3.0 * s4 * s
    b2 = 0.5 * s2 - 1.5 * s3 + 1.5 * s4 - 0.5 * s4 * s
    b3 = 0.5 * s3 - s4 + 0.5 * s4 * s
    b4 = -4.0 * s3 + 7.0 * s4 - 3.0 * s4 * s
    b5 = 1.0 - b0
    d0 = -30.0 * s2 + 60.0 * s3 - 30.0 * s4
    d1 = 1.0 - 18.0 * s2 + 32.0 * s3 - 15.0 * s4
    d2 = s - 4.5 * s2 + 6.0 * s3 - 2.5 * s4
    d3 = 1.5 * s2 - 4.0 * s3 + 2.5 * s4
    d4 = -12.0 * s2 + 28.0 * s3 - 15.0 * s4
    p0 = sa[2]
    v0 = sa[5] * h
    a0 = sa[8] * h2
    p1 = sb[2]
    v1 = sb[5] * h
    a1 = sb[8] * h2
    pitch = b0 * p0 + b1 * v0 + b2 * a0 + b3 * a1 + b4 * v1 + b5 * p1
    rate = (d0 * (p0 - p1) + d1 * v0 + d2 * a0 + d3 * a1 + d4 * v1) / h
    # x and z: acceleration
    e0 = -60.0 * s + 180.0 * s2 - 120.0 * s3
    e1 = -36.0 * s + 96.0 * s2 - 60.0 * s3
    e2 = 1.0 - 9.0 * s + 18.0 * s2 - 10.0 * s3
    e3 = 3.0 * s - 12.0 * s2 + 10.0 * s3
    e4 = -24.0 * s + 84.0 * s2 - 60.0 * s3
    ax = (e0 * (sa[0] - sb[0]) + (e1 * sa[3] + e4 * sb[3]) * h
          + (e2 * sa[6] + e3 * sb[6]) * h2) / h2
    az = (e0 * (sa[1] - sb[1]) + (e1 * sa[4] + e4 * sb[4]) * h
          + (e2 * sa[7] + e3 * sb[7]) * h2) / h2
    return pitch, rate, ax, az


@njit(cache=True, _nrt=False)
def t1_at(t1_t, t1_tab, ja, jb, t_s):
    """T1 values the dynamics needs at ``t_s`` from the table piece that contains it.

    Piece j spans ``t1_t[j]..t1_t[j + 1]``; only pieces ``ja..jb - 1`` (those that cover the
    interval being advanced) are searched, so a time at a piece boundary belongs to the
    piece that starts there, and the interval's end to its last piece. With ``jb = ja + 1``
    this is :func:`hermite5_dynamics` of the two samples at ``(t_s - t1_t[ja]) / length``,
    bit for bit. Returns (pitch_rad, pitch_rate_radps, ax_mps2, az_mps2).
    """
    lo = ja
    hi = jb - 1
    while lo < hi:                  # the last piece that starts at or before t_s
        mid = (lo + hi + 1) // 2
        if t1_t[mid] <= t_s:
            lo = mid
        else:
            hi = mid - 1
    length = t1_t[lo + 1] - t1_t[lo]
    return hermite5_dynamics(t1_tab[lo], t1_tab[lo + 1], length, (t_s - t1_t[lo]) / length)


@njit(cache=True, _nrt=False)
def hermite5(sa, sb, length_s, s, out):
    """Quintic Hermite interpolation of a T1 sample pair.

    Parameters
    ----------
    sa, sb : ndarray, shape (9,)
        Samples at the interval's ends: position (3), velocity (3), acceleration (3).
    length_s : float
        Interval length, s.
    s : float
        Normalized time in [0, 1].
    out : ndarray, shape (9,)
        Output: interpolated position, velocity, acceleration, same layout.
    """
    s2 = s * s
    s3 = s2 * s
    s4 = s3 * s
    s5 = s4 * s
    h = length_s
    h2 = h * h
    # basis functions for p0, v0, a0, a1, v1, p1 and their first and second derivatives
    b0 = 1.0 - 10.0 * s3 + 15.0 * s4 - 6.0 * s5
    b1 = s - 6.0 * s3 + 8.0 * s4 - 3.0 * s5
    b2 = 0.5 * s2 - 1.5 * s3 + 1.5 * s4 - 0.5 * s5
    b3 = 0.5 * s3 - s4 + 0.5 * s5
    b4 = -4.0 * s3 + 7.0 * s4 - 3.0 * s5
    b5 = 10.0 * s3 - 15.0 * s4 + 6.0 * s5
    d0 = -30.0 * s2 + 60.0 * s3 - 30.0 * s4
    d1 = 1.0 - 18.0 * s2 + 32.0 * s3 - 15.0 * s4
    d2 = s - 4.5 * s2 + 6.0 * s3 - 2.5 * s4
    d3 = 1.5 * s2 - 4.0 * s3 + 2.5 * s4
    d4 = -12.0 * s2 + 28.0 * s3 - 15.0 * s4
    d5 = -d0
    e0 = -60.0 * s + 180.0 * s2 - 120.0 * s3
    e1 = -36.0 * s + 96.0 * s2 - 60.0 * s3
    e2 = 1.0 - 9.0 * s + 18.0 * s2 - 10.0 * s3
    e3 = 3.0 * s - 12.0 * s2 + 10.0 * s3
    e4 = -24.0 * s + 84.0 * s2 - 60.0 * s3
    e5 = -e0
    for c in range(3):
        p0 = sa[c]
        v0 = sa[3 + c] * h
        a0 = sa[6 + c] * h2
        p1 = sb[c]
        v1 = sb[3 + c] * h
        a1 = sb[6 + c] * h2
        out[c] = b0 * p0 + b1 * v0 + b2 * a0 + b3 * a1 + b4 * v1 + b5 * p1
        out[3 + c] = (d0 * p0 + d1 * v0 + d2 * a0 + d3 * a1 + d4 * v1 + d5 * p1) / h
        out[6 + c] = (e0 * p0 + e1 * v0 + e2 * a0 + e3 * a1 + e4 * v1 + e5 * p1) / h2


@njit(cache=True)
def make_workspace():
    """Allocate the scratch arrays of :func:`rosw_step` (once per run or per Stepper).

    Returns a tuple: mass-solver scratch (9, 9), force (9), body vectors (8, GEO_COLS),
    qdd (9), M0 generators (9, 9), W factor (9, 4), W couplings (9), W diagonal (9),
    stage increments U (4, 18), M0 U_v (4, 9), stage state (18), joint tangent stiffness
    (9), rhs (9), s_q (9), interpolated T1 sample (9), two solver-order vectors (9), and the
    reuse marker (4): [1, fx, fz, my] when ``mass``, ``force`` and ``geo`` hold the dynamics
    of the current state at the current time with that wrench (set by the drivers after an
    output row; see :func:`mark_reusable`), and the contact's W-matrix update (CW_ROWS, 9;
    :func:`_contact_prepare`).
    """
    return (np.zeros((NQ_MAX, NQ_MAX)), np.zeros(NQ_MAX), np.zeros((GEO_ROWS, GEO_COLS)),
            np.zeros(NQ_MAX), np.zeros((NQ_MAX, NQ_MAX)), np.zeros((NQ_MAX, 4)),
            np.zeros(NQ_MAX), np.zeros(NQ_MAX), np.zeros((STAGES, NY)),
            np.zeros((STAGES, NQ_MAX)), np.zeros(STATE_SIZE), np.zeros(NQ_MAX), np.zeros(NQ_MAX),
            np.zeros(NQ_MAX), np.zeros(9), np.zeros(NQ_MAX), np.zeros(NQ_MAX), np.zeros(4),
            np.zeros((CW_ROWS, NQ_MAX)))


_WORKSPACE_SHAPES = ((NQ_MAX, NQ_MAX), (NQ_MAX,), (GEO_ROWS, GEO_COLS), (NQ_MAX,),
                     (NQ_MAX, NQ_MAX), (NQ_MAX, 4), (NQ_MAX,), (NQ_MAX,), (STAGES, NY),
                     (STAGES, NQ_MAX), (STATE_SIZE,), (NQ_MAX,), (NQ_MAX,), (NQ_MAX,), (9,),
                     (NQ_MAX,),
                     (NQ_MAX,), (4,), (CW_ROWS, NQ_MAX))
WORKSPACE_SIZE = int(sum(np.prod(shape) for shape in _WORKSPACE_SHAPES))
"""Floats in the flat buffer that :func:`workspace_views` splits (the Stepper keeps one)."""

REUSE_OFFSET = int(sum(np.prod(shape) for shape in _WORKSPACE_SHAPES[:17]))
"""Index in that flat buffer of the reuse marker's flag (``workspace_views(buf)[17][0]``).

A caller that changes the packed parameters between steps (``Stepper.set_restraint_pose``)
writes 0 there, so that the next step evaluates the first stage afresh.
"""


@njit(cache=True)
def workspace_views(buf):
    """Split a flat buffer of WORKSPACE_SIZE floats into the arrays of :func:`make_workspace`.

    The Stepper keeps one buffer, so a Python-side call passes one array, not seventeen.
    """
    nn = NQ_MAX * NQ_MAX
    o = 0
    mass = buf[o:o + nn].reshape((NQ_MAX, NQ_MAX))
    o += nn
    force = buf[o:o + NQ_MAX]
    o += NQ_MAX
    geo = buf[o:o + GEO_ROWS * GEO_COLS].reshape((GEO_ROWS, GEO_COLS))
    o += GEO_ROWS * GEO_COLS
    qdd = buf[o:o + NQ_MAX]
    o += NQ_MAX
    gen0 = buf[o:o + nn].reshape((NQ_MAX, NQ_MAX))
    o += nn
    wfac = buf[o:o + 4 * NQ_MAX].reshape((NQ_MAX, 4))
    o += 4 * NQ_MAX
    kappa = buf[o:o + NQ_MAX]
    o += NQ_MAX
    diag = buf[o:o + NQ_MAX]
    o += NQ_MAX
    u = buf[o:o + STAGES * NY].reshape((STAGES, NY))
    o += STAGES * NY
    mu = buf[o:o + STAGES * NQ_MAX].reshape((STAGES, NQ_MAX))
    o += STAGES * NQ_MAX
    ys = buf[o:o + STATE_SIZE]
    o += STATE_SIZE
    kt = buf[o:o + NQ_MAX]
    o += NQ_MAX
    rhs = buf[o:o + NQ_MAX]
    o += NQ_MAX
    sq = buf[o:o + NQ_MAX]
    o += NQ_MAX
    t1 = buf[o:o + 9]
    o += 9
    bs = buf[o:o + NQ_MAX]
    o += NQ_MAX
    xs = buf[o:o + NQ_MAX]
    o += NQ_MAX
    reuse = buf[o:o + 4]
    o += 4
    cw = buf[o:o + CW_ROWS * NQ_MAX].reshape((CW_ROWS, NQ_MAX))
    return (mass, force, geo, qdd, gen0, wfac, kappa, diag, u, mu, ys, kt, rhs, sq, t1, bs,
            xs, reuse, cw)


@njit(cache=True, _nrt=False)
def _k_times(par, kt, x, n, out):
    """Out = K x for the joint/slide tangent stiffness K (absolute-angle coupling)."""
    for i in range(n):
        out[i] = 0.0
    for i in range(NB):
        rel = x[i] - (x[i - 1] if i > 0 else 0.0)
        out[i] += kt[i] * rel
        if i > 0:
            out[i - 1] -= kt[i] * rel
    if n == 9:
        out[8] += kt[8] * x[8]


@njit(cache=True, _nrt=False)
def _factor_w(par, geo, hg, gen0, wfac, kappa, diag, kt, n):
    """Factor W = M0 + h g D + (h g)^2 K in O(n) (K: spring tangent at the step start).

    Call right after dynamics.forces at the step's first stage (it leaves K in ``geo``).

    ``gen0`` holds M0's generators; ``wfac`` receives the factor, ``kappa`` the joint
    couplings and ``diag`` W's diagonal, in the solver order (chain_linalg.py).
    """
    upper = 0.0
    for jnt in range(NB - 1, -1, -1):
        stiff = geo[jnt, 14]          # tangent stiffness, stored by dynamics.forces
        kt[jnt] = stiff
        kap = hg * par[P_C + jnt] + hg * hg * stiff
        pos = solver_position(jnt, n)
        diag[pos] = gen0[pos, 4] + kap + upper
        kappa[pos] = kap if jnt > 0 else 0.0
        upper = kap
    if n == 9:
        kt[8] = par[P_KV]
        diag[7] = gen0[7, 4] + hg * par[P_CV] + hg * hg * par[P_KV]
        kappa[7] = 0.0
    return quasiseparable_factor(gen0, kappa, diag, n, wfac)


@njit(cache=True, _nrt=False)
def _m0_times(gen0, x, n, out, row, xs, ys):
    """Write ``M0 x`` into ``out[row]`` (natural order) with the O(n) product."""
    for k in range(n):
        xs[solver_position(k, n)] = x[k]
    semiseparable_matvec(gen0, xs, n, ys)
    for k in range(n):
        out[row, k] = ys[solver_position(k, n)]


@njit(cache=True, _nrt=False)
def _stage_solve(par, i, h_s, hg, n, ws):
    """Solve stage i's linear system for u_i, given ``rhs = M0 f_v(Y_i)``.

    ``s = h g (f(Y_i) + sum_j c_ij / h u_j)`` (velocity part pre-multiplied by M0), then
    ``W u_v = M0 s_v - h g K s_q`` and ``u_q = s_q + h g u_v``.
    """
    (_mass, scratch, _geo, _qdd, gen0, wfac, kappa, _diag, u, mu, ys, kt, rhs, sq, _t1,
     bs, xs, _reuse, cw) = ws
    inv_h = 1.0 / h_s
    for r in range(n):
        aq = ys[NQ_MAX + r]
        av = rhs[r]
        for j in range(i):
            cij = C_T[i, j] * inv_h
            aq += cij * u[j, r]
            av += cij * mu[j, r]
        sq[r] = hg * aq
        rhs[r] = hg * av
    _k_times(par, kt, sq, n, scratch)
    if cw[4, 0] != 0.0:
        _contact_k_times(cw, sq, n, scratch)
    for r in range(n):
        bs[solver_position(r, n)] = rhs[r] - hg * scratch[r]
    quasiseparable_solve(gen0, kappa, wfac, n, bs, xs)
    if cw[4, 0] != 0.0:
        _contact_correct(cw, n, xs)
    for r in range(n):
        uv = xs[solver_position(r, n)]
        u[i, NQ_MAX + r] = uv
        u[i, r] = sq[r] + hg * uv
        scratch[r] = uv
    _m0_times(gen0, scratch, n, mu, i, bs, xs)


@njit(cache=True, _nrt=False, inline='always')
def _stage_state(y, u, i, ys):
    """Stage i's state ``y + sum_j a_ij u_j``; the elements' carried states as at the start."""
    for k in range(NY):
        acc = y[k]
        for j in range(i):
            acc += A_T[i, j] * u[j, k]
        ys[k] = acc
    for k in range(NY, STATE_SIZE):
        ys[k] = y[k]


@njit(cache=True, _nrt=False)
def rosw_step(par, y, t_s, h_s, t1_t, t1_tab, ja, jb, wrench, ws):
    """One ROS34PW2 step of size ``h_s`` from ``t_s``, in place on the state ``y``.

    Parameters
    ----------
    par : ndarray
        Packed model.
    y : ndarray, shape (18,)
        State: q in y[:9], v in y[9:] (unused slide entries stay 0 without a slide).
    t_s, h_s : float
        Step start and size, s.
    t1_t, t1_tab : ndarray, shapes (m,) and (m, 9)
        T1 table: times, s, and samples (position, velocity, acceleration).
    ja, jb : int
        The pieces that cover the step are ``ja..jb - 1`` (:func:`t1_at`).
    wrench : ndarray, shape (3,)
        External head wrench (fx, fz, my), global frame, held over the step.
    ws : tuple
        Workspace arrays from :func:`make_workspace`.

    Returns
    -------
    bool
        False if a mass or W matrix was not positive definite (a non-finite state).
    """
    (mass, force, geo, qdd, gen0, wfac, kappa, diag, u, mu, ys, kt, rhs, sq, _t1, bs,
     xs, reuse, cw) = ws
    n = int(par[P_N])
    hg = h_s * GAMMA
    fx = wrench[0]
    fz = wrench[1]
    my = wrench[2]
    gravity = par[P_GRAVITY]
    th0 = par[P_T1TH0]
    for i in range(STAGES):
        _stage_state(y, u, i, ys)
        ti = t_s + ALPHA_SUM[i] * h_s
        pitch, om_t1, ax, az = t1_at(t1_t, t1_tab, ja, jb, ti)
        th_t1 = th0 + pitch
        if i == 0:
            if (reuse[0] == 1.0 and t_s == t1_t[ja] and reuse[1] == fx and reuse[2] == fz
                    and reuse[3] == my):
                # the output row just evaluated this state, time and wrench: same numbers
                for r in range(n):
                    for c in range(5):
                        gen0[r, c] = mass[r, c]
            else:
                body_vectors(par, ys, geo)
                forces(par, ys, th_t1, om_t1, -ax, -gravity - az, fx, fz, my, force, geo)
                generators(par, geo, gen0)
            reuse[0] = 0.0
            if not _factor_w(par, geo, hg, gen0, wfac, kappa, diag, kt, n):
                return False
            if not _contact_prepare(geo, hg, gen0, kappa, wfac, n, cw, bs):
                return False
            for r in range(n):
                rhs[r] = force[r]          # M0 * f_v(Y_1) = Q(Y_1)
        else:
            if not accelerations(par, ys, th_t1, om_t1, -ax, -gravity - az, fx, fz, my, mass,
                                 force, geo, qdd):
                return False
            for k in range(n):
                bs[solver_position(k, n)] = qdd[k]
            semiseparable_matvec(gen0, bs, n, xs)
            for k in range(n):
                rhs[k] = xs[solver_position(k, n)]
        _stage_solve(par, i, h_s, hg, n, ws)
    for k in range(NY):
        acc = 0.0
        for j in range(STAGES):
            acc += M_T[j] * u[j, k]
        y[k] += acc
    return True


@njit(cache=True, _nrt=False)
def mark_reusable(ws, wrench):
    """Record that ws holds the dynamics of the current state, time and ``wrench``.

    Call right after a successful ``dynamics.output_row(..., with_dynamics=True)`` on the
    workspace's ``mass, force, geo, qdd``: the next step's first stage then reuses them.
    """
    reuse = ws[17]
    reuse[0] = 1.0
    reuse[1] = wrench[0]
    reuse[2] = wrench[1]
    reuse[3] = wrench[2]


@njit(cache=True, _nrt=False, inline='always')
def _contact_prepare(geo, hg, gen0, kappa, wfac, n, cw, tmp):
    """Set up the rank-2 update of W by the contact (after :func:`_factor_w`).

    Out of contact ``cw[4, 0] = 0`` and W is used as it is; this test is inlined into
    :func:`rosw_step` (a run without a restraint pays no call), the update itself is
    :func:`_contact_update`.
    """
    cw[4, 0] = 0.0
    if geo[contact.CROW, contact.C_ACTIVE] == 0.0:
        return True
    return _contact_update(geo, hg, gen0, kappa, wfac, n, cw, tmp)


@njit(cache=True, _nrt=False)
def _contact_update(geo, hg, gen0, kappa, wfac, n, cw, tmp):
    """Update W by the contact, rank 2, while in contact (:func:`_contact_prepare`).

    In contact, the contact adds ``U C U^T`` to W, ``U = [J_n, J_t]`` (generalized forces of
    unit normal and tangential forces at the contact point, elements/contact.py) and
    ``C = diag(h g c_n + (h g)^2 k_n, h g c_t)`` (normal stiffness k_n, normal damping
    c_n = d_hc F_s, friction damping c_t = mu F_n / v_eps sech^2). Woodbury keeps the solve
    O(n): ``W'^-1 b = x - Z H U^T x`` with ``x = W^-1 b``, ``Z = W^-1 U`` (two solves here)
    and ``H = (I + C U^T Z)^-1 C`` (2 x 2). Returns False if ``I + C U^T Z`` is singular.
    """
    crow = contact.CROW
    for col in range(2):
        for k in range(n):
            value = geo[k, contact.J_N + col]
            cw[col, k] = value
            tmp[solver_position(k, n)] = value
        quasiseparable_solve(gen0, kappa, wfac, n, tmp, cw[2 + col])
    s11 = s12 = s21 = s22 = 0.0
    for k in range(n):
        p = solver_position(k, n)
        s11 += cw[0, k] * cw[2, p]
        s12 += cw[0, k] * cw[3, p]
        s21 += cw[1, k] * cw[2, p]
        s22 += cw[1, k] * cw[3, p]
    kn = geo[crow, contact.C_KN]
    c1 = hg * geo[crow, contact.C_CN] + hg * hg * kn
    c2 = hg * geo[crow, contact.C_CT]
    g11 = 1.0 + c1 * s11
    g12 = c1 * s12
    g21 = c2 * s21
    g22 = 1.0 + c2 * s22
    det = g11 * g22 - g12 * g21
    if not (math.isfinite(det) and det != 0.0):
        return False
    # H = G^-1 C
    cw[4, 0] = 1.0
    cw[4, 1] = kn
    cw[4, 2] = g22 * c1 / det
    cw[4, 3] = -g12 * c2 / det
    cw[4, 4] = -g21 * c1 / det
    cw[4, 5] = g11 * c2 / det
    return True


@njit(cache=True, _nrt=False)
def _contact_k_times(cw, x, n, out):
    """Out += K_c x with the contact stiffness ``K_c = k_n J_n J_n^T`` (natural order).

    Called, not inlined, like :func:`_contact_correct`: inlined, their loops made
    :func:`_stage_solve` too large for LLVM to specialise its solver-order loops for n = 9,
    which cost every stage of a run without a restraint ~240 instructions (docs/core.md).
    """
    dot = 0.0
    for k in range(n):
        dot += cw[0, k] * x[k]
    scale = cw[4, 1] * dot
    for k in range(n):
        out[k] += scale * cw[0, k]


@njit(cache=True, _nrt=False)
def _contact_correct(cw, n, xs):
    """Apply the Woodbury correction to a solve ``xs = W^-1 b`` (solver order).

    Called, not inlined: see :func:`_contact_k_times`.
    """
    un = 0.0
    ut = 0.0
    for k in range(n):
        p = solver_position(k, n)
        un += cw[0, k] * xs[p]
        ut += cw[1, k] * xs[p]
    y1 = cw[4, 2] * un + cw[4, 3] * ut
    y2 = cw[4, 4] * un + cw[4, 5] * ut
    for p in range(n):
        xs[p] -= cw[2, p] * y1 + cw[3, p] * y2


@njit(cache=True, _nrt=False, inline='always')
def finish_step(par, y, th_t1, geo):
    """End of a step (and the start of a run): update the elements' carried states, check.

    The contact raises its largest penetration so far (for the unloading branch of a
    tabulated law) from the new state; ``geo`` is scratch. Returns :func:`check_state`.
    Inlined into its callers, so that a run without a restraint pays one test, not a call.
    """
    if par[contact.P_ON] != 0.0:
        body_vectors(par, y, geo)
        contact.update_state(par, y, th_t1, geo)
    return check_state(par, y, th_t1)


@njit(cache=True, _nrt=False)
def check_state(par, y, th_t1):
    """Return a status code for the state: finite, joints and slide within their limits."""
    n = int(par[P_N])
    for k in range(NY):
        if not math.isfinite(y[k]):
            return STATUS_NONFINITE
    limit = par[P_JOINT_LIMIT]
    for jnt in range(NB):
        rot = joint_rotation(par, y, th_t1, jnt)
        if abs(rot) > limit:
            return STATUS_JOINT_LIMIT + jnt
    if n == 9 and abs(y[8]) > par[P_SLIDE_LIMIT]:
        return STATUS_SLIDE_LIMIT
    return STATUS_OK


@njit(cache=True, _nrt=False)
def advance_interval(par, y, ta_s, tb_s, t1_t, t1_tab, ja, jb, wrench, dt_max_s, ws):
    """Advance ``y`` from ``ta_s`` to ``tb_s`` in ``ceil((tb - ta) / dt_max)`` equal steps.

    T1 comes from the table pieces ``ja..jb - 1`` (:func:`t1_at`); the per-sample rule is the
    two-row table ``t1_t = (ta_s, tb_s)``, ``ja, jb = 0, 1``.

    Returns
    -------
    status : int
        0, or a failure code (dynamics.STATUS_*).
    t_fail_s : float
        End time of the step at which the failure was detected (``tb_s`` when fine).
    """
    length = tb_s - ta_s
    nsteps = int(math.ceil(length / dt_max_s * (1.0 - 1e-12)))
    if nsteps < 1:
        nsteps = 1
    h = length / nsteps
    for k in range(nsteps):
        t = ta_s + k * h
        ok = rosw_step(par, y, t, h, t1_t, t1_tab, ja, jb, wrench, ws)
        t_end = ta_s + (k + 1) * h
        if not ok:
            return STATUS_NONFINITE, t_end
        pitch, _rate, _ax, _az = t1_at(t1_t, t1_tab, ja, jb, t_end)
        status = finish_step(par, y, par[P_T1TH0] + pitch, ws[2])
        if status != STATUS_OK:
            return status, t_end
    return STATUS_OK, tb_s


@njit(cache=True)
def initial_state(par, t1_vel_pitch_radps):
    """State at the initial pose: Table 1 angles, the neck turning rigidly with T1.

    Every absolute angle rate equals T1's pitch rate (a rigid rotation about T1's origin,
    where C7's joint sits); slide at rest; the elements' carried states at 0 (the drivers
    then call :func:`finish_step`, which sets them from the initial pose).
    """
    y = np.zeros(STATE_SIZE)
    y[:NQ_MAX] = initial_coordinates(par)
    for j in range(NB):
        y[NQ_MAX + j] = t1_vel_pitch_radps
    return y


_kernel_cache.guard(globals())
