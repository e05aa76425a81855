"""The head-restraint contact: a circle on the head against a rounded segment on the seat.

Geometry (sagittal plane, core/restraint.py for the parameters). The restraint's front
surface is the set of points at distance ``rho`` (its top radius) from a core segment
[B, A] (A the top end): a straight face at ``angle`` to the vertical with a rounded top.
The segment is fixed relative to T1's origin (attachment ``t1_translation``; with
``t1_rigid`` it also turns with T1's pitch about T1's origin). The head's contact surface is
a circle of radius ``r_head`` whose centre C sits at ``offset`` from the head CG in the head
frame. With Q the point of [B, A] nearest to C and ``d = |C - Q| - rho`` the distance from
C to the surface:

    penetration  delta = max(0, r_head - d),  normal n = (C - Q) / |C - Q| (onto the head)
    normal force F_n = max(0, F_s(delta) (1 + d_hc delta_dot))           (Hunt-Crossley)
    friction     F_t = -mu F_n tanh(v_t / v_eps)                          (regularised Coulomb)

with ``F_s = k delta^n`` (law ``hunt_crossley``) or a tabulated loading curve with a linear
unloading branch of slope ``k_u`` from the largest penetration so far (law ``table``), both
applied at the contact point P = Q + rho n on the restraint surface; ``delta_dot = -v . n``
and ``v_t = v . t``, ``t = (-n_z, n_x)``, v the head's velocity at P relative to the
restraint. The largest penetration so far is a carried state (``max_penetration_m``),
updated at the end of every step (integrator.finish_step), so the Stepper and the batch
carry it alike.

The kernel :func:`evaluate` leaves its results in the scratch row ``geo[8]`` (the chain uses
rows 0-7) and the generalized-force Jacobians of a unit normal and tangential force at P in
``geo[:, 15]`` and ``geo[:, 16]``; the chain adds the force to the head
(dynamics._generalized_forces), the integrator adds ``J^T k J`` and ``J^T c J`` to its
W-matrix by a rank-2 Woodbury update (integrator.py).
"""

import math

import numpy as np
from numba import njit

from enm2d_ros.core import layout
from enm2d_ros.core.elements.chain import P_CG0X, P_CG0Z, P_T1TH0, P_T1X0, P_T1Z0, P_TH0
from enm2d_ros.core.elements.sizes import C1, HEAD, NB, NQ_MAX
from enm2d_ros.core.elements.slide import P_UX, P_UZ
from enm2d_ros.core.layout import Channel, ElementSpec, Param

TABLE_MAX = 16
"""Most points of a tabulated force-penetration curve."""

LAW_HUNT_CROSSLEY = 0.0
LAW_TABLE = 1.0
CROW = NQ_MAX - 1      # the scratch row of geo the contact writes (rows 0-7 are the bodies)
J_N = 15               # geo column of the normal Jacobian
J_T = 16               # geo column of the tangential Jacobian
# geo[CROW, c]: what evaluate leaves there
C_ACTIVE, C_FN, C_FT, C_DELTA, C_FX, C_FZ, C_MY, C_PX, C_PZ, C_KN, C_CN, C_CT, C_ENERGY = range(13)

SPEC = ElementSpec(
    name='contact',
    params=(
        Param('on', 1, '1 with a restraint, 0 without'),
        Param('law', 1, '0 hunt_crossley, 1 table'),
        Param('rigid', 1, '1: the restraint turns with T1 pitch (t1_rigid), 0: translation only'),
        Param('a', 2, 'top end A of the core segment, relative to T1 origin at t = 0, m'),
        Param('b', 2, 'bottom end B of the core segment, relative to T1 origin at t = 0, m'),
        Param('rho', 1, 'top radius (distance of the front surface from the core segment), m'),
        Param('r_head', 1, 'head contact circle radius, m'),
        Param('offset', 2, 'circle centre from the head CG, head frame, m'),
        Param('k', 1, 'Hunt-Crossley stiffness, N/m^n'),
        Param('n', 1, 'Hunt-Crossley exponent'),
        Param('d_hc', 1, 'Hunt-Crossley damping, s/m'),
        Param('mu', 1, 'friction coefficient'),
        Param('v_eps', 1, 'friction regularisation speed, m/s'),
        Param('k_unload', 1, 'unloading slope of the table law, N/m'),
        Param('table_n', 1, 'number of table points'),
        Param('table_d', TABLE_MAX, 'table penetrations, m'),
        Param('table_f', TABLE_MAX, 'table forces, N'),
    ),
    channels=(
        Channel('contact_fn_n', 'N', 'head-restraint normal force on the head (>= 0)'),
        Channel('contact_ft_n', 'N',
                'head-restraint friction force on the head along the surface tangent '
                't = (-n_z, n_x) (upward on a vertical restraint)'),
        Channel('contact_penetration_m', 'm', 'head-restraint penetration delta (0 apart)'),
        Channel('contact_active', '1',
                '1 while the restraint pushes on the head (its force is not zero), else 0'),
        Channel('contact_x_m', 'm',
                'contact point on the restraint surface (nearest the head when apart), x; '
                '0 without a restraint'),
        Channel('contact_z_m', 'm', 'the same point, z'),
        Channel('energy_contact_j', 'J', 'elastic energy stored in the restraint contact'),
        Channel('contact_fx_n', 'N', 'head-restraint force on the head, x (global axes)'),
        Channel('contact_fz_n', 'N', 'head-restraint force on the head, z (global axes)'),
        Channel('contact_my_nm', 'N*m',
                'moment of the head-restraint force about the head CG, +Y'),
    ),
    states=(Param('max_penetration_m', 1, 'largest penetration so far, m'),))

P_ON = layout.param(SPEC, 'on')
P_LAW = layout.param(SPEC, 'law')
P_RIGID = layout.param(SPEC, 'rigid')
P_AX = layout.param(SPEC, 'a')
P_BX = layout.param(SPEC, 'b')
P_RHO = layout.param(SPEC, 'rho')
P_RHEAD = layout.param(SPEC, 'r_head')
P_OFFX = layout.param(SPEC, 'offset')
P_K = layout.param(SPEC, 'k')
P_NEXP = layout.param(SPEC, 'n')
P_DHC = layout.param(SPEC, 'd_hc')
P_MU = layout.param(SPEC, 'mu')
P_VEPS = layout.param(SPEC, 'v_eps')
P_KU = layout.param(SPEC, 'k_unload')
P_TABN = layout.param(SPEC, 'table_n')
P_TABD = layout.param(SPEC, 'table_d')
P_TABF = layout.param(SPEC, 'table_f')
(S_FN, S_FT, S_DELTA, S_ACTIVE, S_X, S_Z, S_ENERGY, S_FX, S_FZ,
 S_MY) = layout.slots(SPEC, [c.name for c in SPEC.channels])
Y_DMAX = 2 * NQ_MAX + layout.state(SPEC, 'max_penetration_m')


def pack(model, par):
    """Write the restraint of ``model`` (None: P_ON = 0, nothing else) into ``par``.

    Needs the chain block packed (initial head CG and angle): placement by backset and
    height is solved here, at t = 0 (core/restraint.py, ``Restraint`` docstring).
    """
    r = getattr(model, 'restraint', None)
    if r is None:
        return
    par[P_ON] = 1.0
    par[P_LAW] = LAW_TABLE if r.law == 'table' else LAW_HUNT_CROSSLEY
    par[P_RIGID] = 1.0 if r.attachment == 't1_rigid' else 0.0
    ax, az, bx, bz = place(r, par[P_CG0X] - par[P_T1X0], par[P_CG0Z] - par[P_T1Z0],
                           par[P_TH0 + HEAD])
    par[P_AX], par[P_AX + 1] = ax, az
    par[P_BX], par[P_BX + 1] = bx, bz
    par[P_RHO] = r.top_radius_m
    par[P_RHEAD] = r.head_radius_m
    par[P_OFFX], par[P_OFFX + 1] = r.head_offset_m
    par[P_K] = r.k_npm
    par[P_NEXP] = r.n
    par[P_DHC] = r.d_hc_spm
    par[P_MU] = r.mu
    par[P_VEPS] = r.v_eps_mps
    par[P_KU] = r.unload_k_npm
    count = len(r.table_penetration_m)
    par[P_TABN] = float(count)
    par[P_TABD:P_TABD + count] = r.table_penetration_m
    par[P_TABF:P_TABF + count] = r.table_force_n


def place(restraint, cg_x, cg_z, head_angle_rad):
    """Core segment ends (A top, B bottom) relative to T1's origin for a restraint, m.

    ``cg_x, cg_z``: the head CG relative to T1's origin at t = 0; ``head_angle_rad`` the
    head's initial angle. Height: the surface's top (A_z + rho) is ``height_m`` above the
    CG. Backset: at the height of the circle's centre, the front surface is ``backset_m``
    behind the head circle's rearmost point (IIHS measures backset horizontally from the
    back of the head to the restraint).
    """
    c = math.cos(head_angle_rad)
    s = math.sin(head_angle_rad)
    ox, oz = restraint.head_offset_m
    cx = cg_x + ox * c + oz * s
    cz = cg_z - ox * s + oz * c
    rho = restraint.top_radius_m
    alpha = restraint.angle_rad
    up_x, up_z = math.sin(alpha), math.cos(alpha)       # along the face, bottom -> top
    nf_x, nf_z = math.cos(alpha), -math.sin(alpha)      # face normal, towards the head
    a_z = cg_z + restraint.height_m - rho
    # the face line: A + rho nf + s up; at height cz: s = (cz - a_z - rho nf_z) / up_z
    s_face = (cz - a_z - rho * nf_z) / up_z
    back_x = cx - restraint.head_radius_m
    a_x = back_x - restraint.backset_m - rho * nf_x - s_face * up_x
    length = restraint.length_m
    return a_x, a_z, a_x - length * up_x, a_z - length * up_z


@njit(cache=True, _nrt=False)
def _table_load(par, delta):
    """Return the table law's loading curve at ``delta``: (force N, slope N/m, energy J)."""
    count = int(par[P_TABN])
    energy = 0.0
    i = 0
    while i < count - 2 and delta >= par[P_TABD + i + 1]:
        d0 = par[P_TABD + i]
        d1 = par[P_TABD + i + 1]
        energy += 0.5 * (par[P_TABF + i] + par[P_TABF + i + 1]) * (d1 - d0)
        i += 1
    d0 = par[P_TABD + i]
    f0 = par[P_TABF + i]
    slope = (par[P_TABF + i + 1] - f0) / (par[P_TABD + i + 1] - d0)
    part = delta - d0
    force = f0 + slope * part
    energy += (f0 + 0.5 * slope * part) * part
    return force, slope, energy


@njit(cache=True, _nrt=False)
def static_force(par, delta, delta_max):
    """Elastic force of the law at penetration ``delta``: (force N, slope N/m, energy J).

    Table law: on the loading curve while ``delta >= delta_max``; below it, on the
    unloading line of slope k_u from the curve's point at ``delta_max`` (never negative).
    """
    if par[P_LAW] == LAW_HUNT_CROSSLEY:
        k = par[P_K]
        n = par[P_NEXP]
        power = math.pow(delta, n)
        return k * power, n * k * math.pow(delta, n - 1.0), k * power * delta / (n + 1.0)
    if delta >= delta_max:
        return _table_load(par, delta)
    top, _slope, _energy = _table_load(par, delta_max)
    ku = par[P_KU]
    force = top - ku * (delta_max - delta)
    if force <= 0.0:
        return 0.0, 0.0, 0.0
    return force, ku, 0.5 * force * force / ku


@njit(cache=True, _nrt=False)
def _geometry(par, y, th_t1, geo):
    """Nearest core point Q, centre C and head CG relative to T1 origin; the distance.

    Returns (qx, qz, cx, cz, gx, gz, dist); body vectors must be in ``geo``.
    """
    gx = geo[HEAD, 8]
    gz = geo[HEAD, 9]
    for j in range(HEAD):
        gx += geo[j, 6]
        gz += geo[j, 7]
    c = geo[HEAD, 0]
    s = geo[HEAD, 1]
    ox = par[P_OFFX]
    oz = par[P_OFFX + 1]
    cx = gx + ox * c + oz * s
    cz = gz - ox * s + oz * c
    ax = par[P_AX]
    az = par[P_AX + 1]
    bx = par[P_BX]
    bz = par[P_BX + 1]
    if par[P_RIGID] != 0.0:
        phi = th_t1 - par[P_T1TH0]
        cp = math.cos(phi)
        sp = math.sin(phi)
        ax, az = ax * cp + az * sp, -ax * sp + az * cp
        bx, bz = bx * cp + bz * sp, -bx * sp + bz * cp
    ex = ax - bx
    ez = az - bz
    u = ((cx - bx) * ex + (cz - bz) * ez) / (ex * ex + ez * ez)
    u = min(1.0, max(0.0, u))
    qx = bx + u * ex
    qz = bz + u * ez
    dist = math.hypot(cx - qx, cz - qz)
    return qx, qz, cx, cz, gx, gz, dist


@njit(cache=True, _nrt=False, inline='always')
def evaluate(par, y, th_t1, om_t1, n, geo):
    """Contact force on the head at this state; results in ``geo[CROW]`` and the Jacobians.

    Body vectors must be in ``geo`` (dynamics.body_vectors). Without a restraint only
    ``geo[CROW, C_ACTIVE] = 0`` is written: this test is inlined into the caller, so a run
    without a restraint pays no call (:func:`_evaluate` is the contact itself).
    """
    geo[CROW, C_ACTIVE] = 0.0
    if par[P_ON] != 0.0:
        _evaluate(par, y, th_t1, om_t1, n, geo)


@njit(cache=True, _nrt=False)
def _evaluate(par, y, th_t1, om_t1, n, geo):
    """Evaluate the contact of :func:`evaluate` with a restraint present (``P_ON != 0``)."""
    qx, qz, cx, cz, gx, gz, dist = _geometry(par, y, th_t1, geo)
    rho = par[P_RHO]
    delta = par[P_RHEAD] + rho - dist
    if dist > 0.0:
        nx = (cx - qx) / dist
        nz = (cz - qz) / dist
    else:
        nx = 1.0
        nz = 0.0
    px = qx + rho * nx
    pz = qz + rho * nz
    geo[CROW, C_PX] = px
    geo[CROW, C_PZ] = pz
    if not delta > 0.0:
        return
    tx = -nz
    tz = nx
    rx = px - gx
    rz = pz - gz
    # generalized forces of unit forces along n and t at P: the point Jacobian's rows
    vn = 0.0
    vt = 0.0
    for k in range(HEAD):
        jn = geo[k, 2] * nx + geo[k, 3] * nz
        jt = geo[k, 2] * tx + geo[k, 3] * tz
        geo[k, 15] = jn
        geo[k, 16] = jt
        vn += jn * y[NQ_MAX + k]
        vt += jt * y[NQ_MAX + k]
    jn = geo[HEAD, 4] * nx + geo[HEAD, 5] * nz + (rz * nx - rx * nz)
    jt = geo[HEAD, 4] * tx + geo[HEAD, 5] * tz + (rz * tx - rx * tz)
    geo[HEAD, 15] = jn
    geo[HEAD, 16] = jt
    vn += jn * y[NQ_MAX + HEAD]
    vt += jt * y[NQ_MAX + HEAD]
    if n == 9:
        c = geo[C1, 0]
        s = geo[C1, 1]
        ux = par[P_UX]
        uz = par[P_UZ]
        dx = ux * c + uz * s
        dz = -ux * s + uz * c
        jn = dx * nx + dz * nz
        jt = dx * tx + dz * tz
        geo[NB, 15] = jn
        geo[NB, 16] = jt
        vn += jn * y[NQ_MAX + NB]
        vt += jt * y[NQ_MAX + NB]
    if par[P_RIGID] != 0.0:
        # the restraint's own velocity at P: om_t1 x P (about T1's origin)
        vn -= om_t1 * (pz * nx - px * nz)
        vt -= om_t1 * (pz * tx - px * tz)
    fs, slope, energy = static_force(par, delta, max(delta, y[Y_DMAX]))
    rate = 1.0 + par[P_DHC] * (-vn)
    fn = fs * rate
    kn = slope * rate
    cn = fs * par[P_DHC]
    if not fn > 0.0:
        fn = 0.0
        kn = 0.0
        cn = 0.0
    th = math.tanh(vt / par[P_VEPS])
    ft = -par[P_MU] * fn * th
    fx = fn * nx + ft * tx
    fz = fn * nz + ft * tz
    geo[CROW, C_ACTIVE] = 1.0
    geo[CROW, C_FN] = fn
    geo[CROW, C_FT] = ft
    geo[CROW, C_DELTA] = delta
    geo[CROW, C_FX] = fx
    geo[CROW, C_FZ] = fz
    geo[CROW, C_MY] = rz * fx - rx * fz
    geo[CROW, C_KN] = max(kn, 0.0)
    geo[CROW, C_CN] = cn
    geo[CROW, C_CT] = par[P_MU] * fn / par[P_VEPS] * (1.0 - th * th)
    geo[CROW, C_ENERGY] = energy


@njit(cache=True, _nrt=False)
def update_state(par, y, th_t1, geo):
    """End of a step: raise the largest penetration so far to the current one."""
    _qx, _qz, _cx, _cz, _gx, _gz, dist = _geometry(par, y, th_t1, geo)
    delta = par[P_RHEAD] + par[P_RHO] - dist
    if delta > y[Y_DMAX]:
        y[Y_DMAX] = delta


@njit(cache=True, _nrt=False)
def write_outputs(par, geo, t1x, t1z, row):
    """Write the contact channels from :func:`evaluate`'s results (T1 origin at t1x, t1z)."""
    active = geo[CROW, C_ACTIVE] != 0.0
    on = par[P_ON] != 0.0
    row[S_FN] = geo[CROW, C_FN] if active else 0.0
    row[S_FT] = geo[CROW, C_FT] if active else 0.0
    row[S_DELTA] = geo[CROW, C_DELTA] if active else 0.0
    # contact = the restraint pushes (force not zero), not the geometric overlap: a foam on
    # its unloading line, or a fast-receding head, can overlap with zero force; the head has
    # then left the surface (T-HRC(end)), and the wrench the dynamics node publishes is the
    # only contact a ROS consumer sees, so the flag is the same rule on the same numbers
    pushing = active and (geo[CROW, C_FX] != 0.0 or geo[CROW, C_FZ] != 0.0)
    row[S_ACTIVE] = 1.0 if pushing else 0.0
    row[S_X] = t1x + geo[CROW, C_PX] if on else 0.0
    row[S_Z] = t1z + geo[CROW, C_PZ] if on else 0.0
    row[S_ENERGY] = geo[CROW, C_ENERGY] if active else 0.0
    row[S_FX] = geo[CROW, C_FX] if active else 0.0
    row[S_FZ] = geo[CROW, C_FZ] if active else 0.0
    row[S_MY] = geo[CROW, C_MY] if active else 0.0


def outline_relative_m(model, points=24):
    """Return the restraint's outline relative to T1's origin at t = 0, (n, 2) m, or None.

    For drawing (markers, report): place it at T1's origin (and, with ``t1_rigid``, turn
    it by T1's pitch change) with :func:`place_outline`.
    """
    if getattr(model, 'restraint', None) is None:
        return None
    from enm2d_ros.core.dynamics import pack_model
    x, z = surface_polyline(pack_model(model), 0.0, 0.0, points=points)
    return np.column_stack([x, z])


def place_outline(outline_rel, restraint, t1x_m, t1z_m, t1_pitch_change_rad=0.0):
    """Global (x, z) arrays of an outline from :func:`outline_relative_m` at a T1 pose."""
    pts = np.asarray(outline_rel, dtype=float)
    if restraint.attachment == 't1_rigid' and t1_pitch_change_rad != 0.0:
        c = math.cos(t1_pitch_change_rad)
        s = math.sin(t1_pitch_change_rad)
        pts = np.column_stack([pts[:, 0] * c + pts[:, 1] * s, -pts[:, 0] * s + pts[:, 1] * c])
    return pts[:, 0] + t1x_m, pts[:, 1] + t1z_m


def surface_polyline(par, t1x, t1z, th_t1_rad=None, points=24):
    """Return the restraint's front surface as (x, z) arrays, global frame (for drawing).

    The straight face from the bottom and the rounded top (half circle), m; None without a
    restraint. ``t1x, t1z``: T1 origin; ``th_t1_rad``: T1 angle (only with t1_rigid).
    """
    if par[P_ON] == 0.0:
        return None
    a = np.array(par[P_AX:P_AX + 2])
    b = np.array(par[P_BX:P_BX + 2])
    if par[P_RIGID] != 0.0 and th_t1_rad is not None:
        phi = th_t1_rad - par[P_T1TH0]
        rot = np.array([[math.cos(phi), math.sin(phi)], [-math.sin(phi), math.cos(phi)]])
        a, b = rot @ a, rot @ b
    rho = par[P_RHO]
    e = (a - b) / np.linalg.norm(a - b)
    nf = np.array([e[1], -e[0]])                  # towards the head (+x for a vertical face)
    start = math.atan2(nf[1], nf[0])
    arc = np.linspace(start, start + math.pi, points)
    face = np.array([b + rho * nf, a + rho * nf])
    top = a + rho * np.column_stack([np.cos(arc), np.sin(arc)])
    line = np.vstack([face, top])
    return line[:, 0] + t1x, line[:, 1] + t1z
