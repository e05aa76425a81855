"""The input of a criteria evaluation: SI arrays on one time base.

Columns of the simulator's CSV / SimulationResult and the fields they fill:

    time_s            -> t_s            s
    head_cg_ax_mps2   -> head_ax_mps2   m/s^2  head-CG acceleration, x (global frame)
    head_cg_az_mps2   -> head_az_mps2   m/s^2  head-CG acceleration, z (global frame)
    oc_fx_sae_n       -> fx_sae_n       N      upper-neck shear on the head, + anterior
    oc_fz_sae_n       -> fz_sae_n       N      upper-neck axial force on the head, + tension
    oc_my_sae_nm      -> my_sae_nm      N*m    upper-neck moment on the head, + flexion
    t1_ax_mps2        -> t1_ax_mps2     m/s^2  T1 x acceleration (optional, NIC)
    oc_ax_mps2        -> oc_ax_mps2     m/s^2  OC x acceleration (optional, NIC)
    t1_vx_mps         -> t1_vx_mps      m/s    T1 x velocity (optional, NIC)
    oc_vx_mps         -> oc_vx_mps      m/s    OC x velocity (optional, NIC)
    head_cg_vx_mps    -> head_vx_mps    m/s    head-CG x velocity (optional, rebound velocity)
    contact_active    -> contact_active 1      head-restraint contact: 1.0 in contact, else 0.0
                                               (optional; absent = no contact channel)

The loads follow the SAE J211 upper-neck convention of conventions.py.
"""

from dataclasses import dataclass, fields

import numpy as np

from enm2d_ros.core.criteria.validation import check_channel, check_time_base
from enm2d_ros.core.errors import InputDataError

COLUMN_OF_FIELD = {
    't_s': 'time_s',
    'head_ax_mps2': 'head_cg_ax_mps2',
    'head_az_mps2': 'head_cg_az_mps2',
    'fx_sae_n': 'oc_fx_sae_n',
    'fz_sae_n': 'oc_fz_sae_n',
    'my_sae_nm': 'oc_my_sae_nm',
    't1_ax_mps2': 't1_ax_mps2',
    'oc_ax_mps2': 'oc_ax_mps2',
    't1_vx_mps': 't1_vx_mps',
    'oc_vx_mps': 'oc_vx_mps',
    'head_vx_mps': 'head_cg_vx_mps',
    'contact_active': 'contact_active',
}
"""Dataclass field -> simulator column name."""

REQUIRED_FIELDS = ('t_s', 'head_ax_mps2', 'head_az_mps2', 'fx_sae_n', 'fz_sae_n', 'my_sae_nm')
OPTIONAL_PAIRS = (('t1_ax_mps2', 'oc_ax_mps2'), ('t1_vx_mps', 'oc_vx_mps'))
OPTIONAL_SINGLES = ('head_vx_mps', 'contact_active')
REQUIRED_COLUMNS = tuple(COLUMN_OF_FIELD[f] for f in REQUIRED_FIELDS)
OPTIONAL_COLUMNS = (tuple(COLUMN_OF_FIELD[f] for pair in OPTIONAL_PAIRS for f in pair)
                    + tuple(COLUMN_OF_FIELD[f] for f in OPTIONAL_SINGLES))


@dataclass(frozen=True, eq=False)
class CriteriaInput:
    """Signals for the injury criteria, SI units, one time base (checked on creation).

    Attributes
    ----------
    t_s : ndarray
        Sample times, in s (strictly increasing, finite).
    head_ax_mps2, head_az_mps2 : ndarray
        Head-CG acceleration components in the sagittal plane, in m/s^2.
    fx_sae_n, fz_sae_n : ndarray
        SAE J211 upper-neck force on the head: shear (+ anterior) and axial (+ tension),
        in N.
    my_sae_nm : ndarray
        SAE J211 upper-neck moment on the head (+ flexion), in N*m.
    t1_ax_mps2, oc_ax_mps2 : ndarray or None
        x accelerations of T1 and of the head at the occipital condyles, in m/s^2 (NIC;
        both or neither).
    t1_vx_mps, oc_vx_mps : ndarray or None
        x velocities of T1 and OC, in m/s (NIC from velocities; both or neither).
    head_vx_mps : ndarray or None
        Head-CG x velocity, in m/s (head rebound velocity, with t1_vx_mps as the sled's).
    contact_active : ndarray or None
        Head-restraint contact flag per sample: 1.0 in contact, 0.0 not (T-HRC, contact
        duration, the end of the NIC window). None: the input has no contact channel,
        which the rear-impact criteria treat as no contact.
    """

    t_s: np.ndarray
    head_ax_mps2: np.ndarray
    head_az_mps2: np.ndarray
    fx_sae_n: np.ndarray
    fz_sae_n: np.ndarray
    my_sae_nm: np.ndarray
    t1_ax_mps2: np.ndarray | None = None
    oc_ax_mps2: np.ndarray | None = None
    t1_vx_mps: np.ndarray | None = None
    oc_vx_mps: np.ndarray | None = None
    head_vx_mps: np.ndarray | None = None
    contact_active: np.ndarray | None = None

    def __post_init__(self):
        t = check_time_base(self.t_s, _label('t_s'))
        object.__setattr__(self, 't_s', t)
        for f in fields(self)[1:]:
            value = getattr(self, f.name)
            if value is None:
                if f.name in REQUIRED_FIELDS:
                    raise InputDataError(f'channel {_label(f.name)} is required')
                continue
            object.__setattr__(self, f.name, check_channel(value, _label(f.name), t))
        _check_pairs({f.name for f in fields(self) if getattr(self, f.name) is not None})
        if self.contact_active is not None:
            _check_contact_flags(self.contact_active, t)

    @property
    def has_nic_accelerations(self):
        """True when T1 and OC x accelerations are present."""
        return self.t1_ax_mps2 is not None

    @property
    def has_nic_velocities(self):
        """True when T1 and OC x velocities are present."""
        return self.t1_vx_mps is not None

    @classmethod
    def from_columns(cls, mapping):
        """Build from a mapping of simulator column names to arrays.

        Parameters
        ----------
        mapping : Mapping[str, array_like]
            Must hold REQUIRED_COLUMNS; OPTIONAL_COLUMNS are used when present; any other
            column is ignored.

        Returns
        -------
        CriteriaInput
        """
        missing = [c for c in REQUIRED_COLUMNS if c not in mapping]
        if missing:
            raise InputDataError(f'missing column(s): {", ".join(missing)}; the criteria need '
                                 f'{", ".join(REQUIRED_COLUMNS)}')
        kwargs = {f: mapping[c] for f, c in COLUMN_OF_FIELD.items() if c in mapping}
        return cls(**kwargs)

    @classmethod
    def from_result(cls, result):
        """Build from a SimulationResult (``t_s``, ``channels``, ``result[name]``)."""
        columns = {'time_s': result.t_s}
        for column in REQUIRED_COLUMNS[1:] + OPTIONAL_COLUMNS:
            if column in result.channels:
                columns[column] = result[column]
        return cls.from_columns(columns)


def check_block(t_s, data, channels):
    """Return the time base and field -> (records, samples) views of a block of records.

    The checks of :class:`CriteriaInput`, once for a block of records on one time base (a
    sweep chunk's runs, laid out as ``simulate_many``'s BatchResult): the required columns,
    both or neither of a pair, every channel used finite, the contact flags 0.0 or 1.0.

    Parameters
    ----------
    t_s : array_like
        Sample times, in s.
    data : array_like
        Samples, shape (records, samples, channels).
    channels : sequence of str
        Simulator column names of ``data``'s last axis: REQUIRED_COLUMNS but time_s, and
        OPTIONAL_COLUMNS when present; any other is ignored.

    Returns
    -------
    t_s : ndarray
    block : dict
        CriteriaInput field name -> (records, samples) view of ``data``, for each column.

    Raises
    ------
    InputDataError
        Naming the column, the record (its row) and the sample.
    """
    t = check_time_base(t_s, _label('t_s'))
    x = np.asarray(data, dtype=float)
    if x.ndim != 3 or x.shape[0] == 0 or x.shape[1:] != (t.size, len(channels)):
        raise InputDataError(f'the records must have shape (records >= 1, {t.size} samples, '
                             f'{len(channels)} channels), got {x.shape}')
    missing = [c for c in REQUIRED_COLUMNS[1:] if c not in channels]
    if missing:
        raise InputDataError(f'missing column(s): {", ".join(missing)}; the criteria need '
                             f'{", ".join(REQUIRED_COLUMNS[1:])}')
    index = {name: c for c, name in enumerate(channels)}
    block = {field: x[:, :, index[column]] for field, column in COLUMN_OF_FIELD.items()
             if field != 't_s' and column in index}
    if not np.isfinite(x).all():     # the common case first; else find one the criteria use
        for field, values in block.items():
            bad = ~np.isfinite(values)
            if bad.any():
                m, i = (int(k) for k in np.argwhere(bad)[0])
                raise InputDataError(f'record {m}: channel {_label(field)} has a non-finite '
                                     f'value ({values[m, i]}) at sample {i} (t = {t[i]:.9g} s)')
    _check_pairs(block)
    if 'contact_active' in block:
        _check_contact_flags(block['contact_active'], t)
    return t, block


def _check_pairs(present):
    """Raise unless ``present`` (field names) holds both or neither field of each pair."""
    for first, second in OPTIONAL_PAIRS:
        if (first in present) != (second in present):
            given, missing = (first, second) if second not in present else (second, first)
            raise InputDataError(f'channel {_label(given)} is given without '
                                 f'{_label(missing)}: give both or neither')


def _check_contact_flags(flags, t_s):
    """Raise unless every flag (one record's, or (records, samples)) is 0.0 or 1.0."""
    bad = (flags != 0.0) & (flags != 1.0)
    if not bad.any():
        return
    where = tuple(int(k) for k in np.argwhere(bad)[0])
    record = f'record {where[0]}: ' if len(where) == 2 else ''
    i = where[-1]
    raise InputDataError(f'{record}channel {_label("contact_active")}: sample {i} '
                         f'(t = {t_s[i]:.9g} s) is {float(flags[where])!r}; a contact flag '
                         'is 1.0 (in contact) or 0.0')


def _label(field_name):
    column = COLUMN_OF_FIELD[field_name]
    if column == field_name:
        return field_name
    return f'{field_name} (column {column})'
