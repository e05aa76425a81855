"""The study file: what to vary, over which ranges, with which design (docs/sweep.md).

::

    name: backset-height-severity
    model: v1                       # a model file, or a name in config/models
    pulse: half_sine:peak_g=12,delta_v_kmh=10   # base pulse spec (docs/pulses.md)
    restraint: passive_default      # head restraint file, or a name in config/restraints
    active_restraint: default       # optional: a law moving it (config/active_restraints)
    seat: lab_rigid_seat            # optional: T1 from a seat model (config/seats)
    simulation: {duration_ms: 200, output_ms: 0.1, dt_ms: 0.5}
    criteria: {filter: false, thresholds: null, nic_contact_time_ms: null}
    factors:
      pulse.delta_v_kmh: {min: 8, max: 16}          # a range (scale: linear | log)
      model.B2_C7/T1: {min: 20, max: 40, points: 3} # points: for the grid design
      model.spring_angle_unit: {levels: [rad, deg]} # levels
      active_restraint.delay_ms: {min: 0, max: 10}  # a key of the active restraint file
      seat.torso.ramping.stiffness_npm: {min: 2e4, max: 8e4}  # a seat file field path
    design: {kind: lhs, runs: 64, seed: 7}  # grid | lhs | sobol | halton | saltelli
    chunk_size: 32
    report: {tradeoff: [nic, nkm_max], rank_by: nic}

:func:`load_study` checks all of it and every factor at the ends of its range on the base
case; a bad key is refused with ``StudyError('<file>: <key path>: <why>')``.
"""

import dataclasses
import math
import numbers
import os

import numpy as np
import yaml

from enm2d_ros.core.active_restraint import active_restraint_from_dict
from enm2d_ros.core.conventions import MS_PER_S
from enm2d_ros.core.criteria import REPORT_KEYS, CriteriaConfig
from enm2d_ros.core.errors import Enm2dError, ParameterError
from enm2d_ros.core.parameters import load_model
from enm2d_ros.core.pulses import parse_pulse_spec
from enm2d_ros.core.restraint import load_restraint
from enm2d_ros.core.seat import seat_from_dict
from enm2d_ros.core.yaml_io import read_yaml
from enm2d_ros.resources import config_path
from enm2d_ros.sweep import factors as factor_groups

DESIGN_KINDS = ('grid', 'lhs', 'sobol', 'halton', 'saltelli')
"""grid: every combination; lhs/sobol/halton: scipy.stats.qmc; saltelli: SALib's Saltelli
sampling (N (d + 2) runs), the design Sobol indices are computed from."""

CRITERIA_VALUES = tuple(k for k in REPORT_KEYS if not k.endswith(('_s', '_status', '_case',
                                                                  '_source'))
                        and k not in ('status', 'filtered')) + ('contact_fn_max_n',)
"""Numeric criterion columns a report may rank or plot by (hic15, nkm_max, nic...)."""

_TOP_KEYS = ('name', 'model', 'pulse', 'restraint', 'active_restraint', 'seat',
             'simulation', 'criteria', 'factors', 'design', 'chunk_size', 'report')
_SIMULATION_KEYS = {'duration_ms': 300.0, 'output_ms': 0.1, 'dt_ms': 0.5}
_CRITERIA_KEYS = ('filter', 'thresholds', 'nic_contact_time_ms')
_FACTOR_KEYS = ('min', 'max', 'scale', 'points', 'levels')
_DESIGN_KEYS = ('kind', 'runs', 'base_runs', 'seed')
_REPORT_KEYS = ('tradeoff', 'rank_by', 'best')
DEFAULT_CHUNK_SIZE = 64


class StudyError(ParameterError):
    """A study file that cannot be run; the message names the file and the key."""


@dataclasses.dataclass(frozen=True)
class Factor:
    """One study factor: a range (``low``..``high``, linear or log) or a list of levels.

    Attributes
    ----------
    key : str
        ``group.name``.
    low, high : float or None
        Range ends (None for levels).
    scale : str
        'linear' or 'log' (ranges).
    points : int or None
        Grid points over the range (grid design).
    levels : tuple or None
        The values of a levels factor (numbers, booleans or text).
    """

    key: str
    low: float = None
    high: float = None
    scale: str = 'linear'
    points: int = None
    levels: tuple = None

    @property
    def kind(self):
        """Return 'levels' or 'range'."""
        return 'levels' if self.levels is not None else 'range'

    @property
    def arrow_type(self):
        """Return the column type: 'float64', 'bool' or 'string'."""
        if self.levels is None:
            return 'float64'
        if all(isinstance(v, bool) for v in self.levels):
            return 'bool'
        if all(isinstance(v, numbers.Real) and not isinstance(v, bool) for v in self.levels):
            return 'float64'
        return 'string'

    def values_at(self, u):
        """Map unit-interval coordinates ``u`` (array) to factor values (numpy array)."""
        u = np.asarray(u, dtype=float)
        if self.levels is not None:
            index = np.minimum((u * len(self.levels)).astype(np.int64), len(self.levels) - 1)
            column = np.empty(u.shape[0], dtype=object)
            column[:] = [self.levels[i] for i in index]
            return column.astype(float) if self.arrow_type == 'float64' else column
        if self.scale == 'log':
            return np.exp(np.log(self.low) + u * (np.log(self.high) - np.log(self.low)))
        return self.low + u * (self.high - self.low)

    def grid_values(self):
        """Return the grid design's values of this factor (levels, or ``points`` points)."""
        if self.levels is not None:
            return list(self.levels)
        return list(self.values_at(np.linspace(0.0, 1.0, self.points)))

    def end_values(self):
        """Return the values checked on the base case when the study is loaded."""
        return list(self.levels) if self.levels is not None else [self.low, self.high]


@dataclasses.dataclass(frozen=True)
class DesignSpec:
    """The design: ``kind`` (DESIGN_KINDS), ``runs`` or ``base_runs``, ``seed``."""

    kind: str
    runs: int = None
    base_runs: int = None
    seed: int = None


@dataclasses.dataclass(frozen=True, eq=False)
class Study:
    """A checked study file.

    Attributes
    ----------
    name : str
    path : str
        The study file.
    text : str
        Its content (stored beside the results; a resume must find the same).
    model_path : str
        The model file the base model came from.
    restraint_path : str or None
    active_restraint_path : str or None
        The active head restraint file (study key ``active_restraint``).
    seat_path : str or None
        The seat file (study key ``seat``).
    base : factors.Case
        The base case every run starts from.
    duration_s, output_s, dt_s : float
        Simulated time, output interval, largest integration step.
    criteria : CriteriaConfig
    factors : tuple of Factor
    design : DesignSpec
    chunk_size : int
        Runs per Dask task (one simulate_many call).
    tradeoff : tuple of str
        Two criteria for the trade-off plot.
    rank_by : str
        Criterion the table of best designs is sorted by (ascending).
    best : int
        Rows in that table.
    """

    name: str
    path: str
    text: str
    model_path: str
    restraint_path: str
    active_restraint_path: str
    seat_path: str
    base: factor_groups.Case
    duration_s: float
    output_s: float
    dt_s: float
    criteria: CriteriaConfig
    factors: tuple
    design: DesignSpec
    chunk_size: int
    tradeoff: tuple
    rank_by: str
    best: int

    @property
    def factor_keys(self):
        """Return the factor keys in file order."""
        return tuple(f.key for f in self.factors)


def _fail(where, message):
    raise StudyError(f'{where}: {message}')


def _mapping(value, where, allowed):
    if not isinstance(value, dict):
        _fail(where, f'expected a mapping, got {type(value).__name__}')
    for key in value:
        if key not in allowed:
            _fail(f'{where}.{key}' if where else str(key),
                  f'unknown key (expected some of {", ".join(allowed)})')
    return value


def _number(value, where, *, positive=False):
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or not math.isfinite(
            value):
        _fail(where, f'expected a finite number, got {value!r}')
    if positive and not value > 0:
        _fail(where, f'must be > 0, got {value!r}')
    return float(value)


def _integer(value, where, minimum):
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < minimum:
        _fail(where, f'expected an integer >= {minimum}, got {value!r}')
    return int(value)


def _resolve_file(text, study_dir, folder):
    """Return a file path: relative to the study file, or a name in config/<folder>."""
    candidate = os.path.join(study_dir, str(text))
    if os.path.isfile(candidate):
        return os.path.normpath(candidate)
    try:
        return config_path(folder, f'{text}.yaml')
    except ParameterError:
        return candidate


def _load_file(path, key, what, from_dict):
    """Return ``(mapping, checked object)`` of a study's file; StudyError naming ``key``.

    The mapping is kept in the base case: factors set a value in it and check it again
    with ``from_dict`` (the file loader's own checks).
    """
    try:
        content = read_yaml(path, what)
        return content, from_dict(content, path)
    except Enm2dError as error:
        _fail(key, str(error))


def _factor(key, raw, where):
    if not isinstance(raw, dict):
        _fail(where, 'expected a mapping with min/max or levels')
    _mapping(raw, where, _FACTOR_KEYS)
    if 'levels' in raw:
        extra = [k for k in raw if k != 'levels']
        if extra:
            _fail(f'{where}.{extra[0]}', 'a levels factor takes only "levels"')
        levels = raw['levels']
        if not isinstance(levels, list) or not levels:
            _fail(f'{where}.levels', f'expected a non-empty list, got {levels!r}')
        if len(set(map(repr, levels))) != len(levels):
            _fail(f'{where}.levels', 'a level is given twice')
        for index, level in enumerate(levels):
            if not isinstance(level, (numbers.Real, str)) or (
                    isinstance(level, float) and not math.isfinite(level)):
                _fail(f'{where}.levels[{index}]', f'expected a number, true/false or a text, '
                      f'got {level!r}')
        return Factor(key, levels=tuple(levels))
    for name in ('min', 'max'):
        if name not in raw:
            _fail(f'{where}.{name}', 'missing (give min and max, or levels)')
    low = _number(raw['min'], f'{where}.min')
    high = _number(raw['max'], f'{where}.max')
    if not high > low:
        _fail(where, f'empty range: min {low:g} must be below max {high:g}')
    scale = raw.get('scale', 'linear')
    if scale not in ('linear', 'log'):
        _fail(f'{where}.scale', f"expected 'linear' or 'log', got {scale!r}")
    if scale == 'log' and not low > 0:
        _fail(f'{where}.min', f'a log range needs min > 0, got {low:g}')
    points = raw.get('points')
    if points is not None:
        points = _integer(points, f'{where}.points', 2)
    return Factor(key, low=low, high=high, scale=scale, points=points)


def _design(raw, factors, where='design'):
    _mapping(raw, where, _DESIGN_KEYS)
    kind = raw.get('kind')
    if kind not in DESIGN_KINDS:
        _fail(f'{where}.kind', f'expected one of {", ".join(DESIGN_KINDS)}, got {kind!r}')
    if kind == 'grid':
        for key in ('runs', 'base_runs', 'seed'):
            if key in raw:
                _fail(f'{where}.{key}', 'a grid design has no ' + key + " (the factors' "
                      'levels and points make the grid)')
        for f in factors:
            if f.kind == 'range' and f.points is None:
                _fail(f'factors.{f.key}.points', 'a range factor of a grid design needs '
                      'points (>= 2)')
        return DesignSpec(kind)
    if 'seed' not in raw:
        _fail(f'{where}.seed', f'a {kind} design needs a seed (an integer) to be reproducible')
    seed = _integer(raw['seed'], f'{where}.seed', 0)
    size_key = 'base_runs' if kind == 'saltelli' else 'runs'
    other = 'runs' if kind == 'saltelli' else 'base_runs'
    if other in raw:
        _fail(f'{where}.{other}', f'a {kind} design takes {size_key}, not {other}')
    if size_key not in raw:
        _fail(f'{where}.{size_key}', 'missing')
    size = _integer(raw[size_key], f'{where}.{size_key}', 2)
    if kind in ('sobol', 'saltelli') and size & (size - 1):
        _fail(f'{where}.{size_key}', f'a {kind} design needs a power of 2 (balance of the '
              f'Sobol sequence), got {size}')
    return DesignSpec(kind, runs=size if kind != 'saltelli' else None,
                      base_runs=size if kind == 'saltelli' else None, seed=seed)


def _criteria(raw, study_dir):
    raw = _mapping(raw or {}, 'criteria', _CRITERIA_KEYS)
    enabled = raw.get('filter', False)
    if not isinstance(enabled, bool):
        _fail('criteria.filter', f'expected true or false, got {enabled!r}')
    thresholds = raw.get('thresholds')
    if thresholds is not None:
        thresholds = os.path.normpath(os.path.join(study_dir, str(thresholds)))
    contact = raw.get('nic_contact_time_ms')
    if contact is not None:
        contact = _number(contact, 'criteria.nic_contact_time_ms', positive=True) / MS_PER_S
    try:
        return CriteriaConfig(filter_enabled=enabled, thresholds_path=thresholds,
                              nic_contact_time_s=contact)
    except Enm2dError as error:
        _fail('criteria', str(error))


def report_options(raw):
    """Return ``(tradeoff, rank_by, best)`` of a study's ``report`` section (raw mapping)."""
    raw = _mapping(raw or {}, 'report', _REPORT_KEYS)
    tradeoff = raw.get('tradeoff', ['nic', 'nkm_max'])
    if not isinstance(tradeoff, list) or len(tradeoff) != 2 or tradeoff[0] == tradeoff[1]:
        _fail('report.tradeoff', f'expected two different criteria, got {tradeoff!r}')
    rank_by = raw.get('rank_by', tradeoff[0])
    for where, name in (('report.tradeoff', tradeoff[0]), ('report.tradeoff', tradeoff[1]),
                        ('report.rank_by', rank_by)):
        if name not in CRITERIA_VALUES:
            _fail(where, f'unknown criterion {name!r} (known: {", ".join(CRITERIA_VALUES)})')
    best = _integer(raw.get('best', 10), 'report.best', 1)
    return tuple(tradeoff), rank_by, best


def parse_study(raw, *, path='<study>', text=''):
    """Check a parsed study document; return a :class:`Study` (see the module docstring)."""
    study_dir = os.path.dirname(os.path.abspath(path))
    try:
        return _parse(raw, path, text, study_dir)
    except StudyError as error:
        raise StudyError(f'{path}: {error}') from None


def _base_case(raw, study_dir):
    """Return the base case and the paths of its files (model, restraint, active, seat)."""
    model_path = _resolve_file(raw['model'], study_dir, 'models')
    try:
        model = load_model(model_path)
    except Enm2dError as error:
        _fail('model', str(error))
    try:
        pulse_spec = parse_pulse_spec(str(raw.get('pulse', 'lab_standin')))
    except Enm2dError as error:
        _fail('pulse', str(error))
    restraint_path, restraint = None, None
    if raw.get('restraint') is not None:
        restraint_path = _resolve_file(raw['restraint'], study_dir, 'restraints')
        try:
            restraint = load_restraint(restraint_path)
        except Enm2dError as error:
            _fail('restraint', str(error))
        model = model.with_restraint(restraint)
    active_path, active, active_file = None, None, None
    if raw.get('active_restraint') is not None:
        if restraint is None:
            _fail('active_restraint', 'an active restraint moves the head restraint: give '
                  'the study key "restraint" too (a restraint file or a name in '
                  'config/restraints)')
        active_path = _resolve_file(raw['active_restraint'], study_dir, 'active_restraints')
        active_file, active = _load_file(active_path, 'active_restraint', 'active restraint '
                                         'file', active_restraint_from_dict)
    seat_path, seat, seat_file = None, None, None
    if raw.get('seat') is not None:
        seat_path = _resolve_file(raw['seat'], study_dir, 'seats')
        seat_file, seat = _load_file(seat_path, 'seat', 'seat file', seat_from_dict)
    files = {'model_path': os.path.abspath(model_path), 'restraint_path': restraint_path,
             'active_restraint_path': active_path, 'seat_path': seat_path}
    return factor_groups.Case(model=model, pulse_spec=pulse_spec, restraint=restraint,
                              active_restraint=active, active_restraint_file=active_file,
                              seat=seat, seat_file=seat_file), files


def _parse(raw, path, text, study_dir):
    _mapping(raw, '', _TOP_KEYS)
    for key in ('name', 'model', 'factors', 'design'):
        if key not in raw:
            _fail(key, 'missing')
    name = raw['name']
    if not isinstance(name, str) or not name.strip():
        _fail('name', 'expected a non-empty text')
    base, files = _base_case(raw, study_dir)
    simulation = _mapping(raw.get('simulation') or {}, 'simulation', tuple(_SIMULATION_KEYS))
    sim = {k[:-3] + '_s': _number(simulation.get(k, default), f'simulation.{k}',
                                  positive=True) / MS_PER_S
           for k, default in _SIMULATION_KEYS.items()}
    if sim['output_s'] > sim['duration_s']:
        _fail('simulation.output_ms', 'longer than duration_ms')
    factors_raw = raw['factors']
    if not isinstance(factors_raw, dict) or not factors_raw:
        _fail('factors', 'expected a non-empty mapping of factor -> range or levels')
    factors = []
    for key, spec in factors_raw.items():
        where = f'factors.{key}'
        try:
            factor_groups.split_key(key)
        except Enm2dError as error:
            _fail(where, str(error))
        factor = _factor(str(key), spec, where)
        for value in factor.end_values():
            try:
                factor_groups.check_factor(factor.key, base, value)
            except Enm2dError as error:
                _fail(where, str(error))
        factors.append(factor)
    design = _design(raw['design'], factors)
    chunk_size = _integer(raw.get('chunk_size', DEFAULT_CHUNK_SIZE), 'chunk_size', 1)
    tradeoff, rank_by, best = report_options(raw.get('report'))
    criteria = _criteria(raw.get('criteria'), study_dir)
    if files['restraint_path'] is not None and criteria.nic_contact_time_s is not None:
        _fail('criteria.nic_contact_time_ms', 'a study with a restraint ends the NIC window at '
              "each run's own end of contact (its contact_active channel); remove this key")
    return Study(name=name.strip(), path=os.path.abspath(path), text=text,
                 base=base, duration_s=sim['duration_s'],
                 output_s=sim['output_s'], dt_s=sim['dt_s'],
                 criteria=criteria, factors=tuple(factors),
                 design=design, chunk_size=chunk_size, tradeoff=tradeoff, rank_by=rank_by,
                 best=best, **files)


def load_study(path):
    """Read and check a study file; return a :class:`Study` (StudyError naming the key)."""
    path = os.fspath(path)
    try:
        with open(path, encoding='utf-8') as stream:
            text = stream.read()
    except OSError as error:
        raise StudyError(f'{path}: cannot read the study file: {error.strerror or error}') \
            from None
    try:
        raw = yaml.safe_load(text)
    except yaml.YAMLError as error:
        raise StudyError(f'{path}: not valid YAML: {error}') from None
    return parse_study(raw, path=path, text=text)
