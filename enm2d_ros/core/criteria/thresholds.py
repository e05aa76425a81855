"""Threshold tables (config/criteria_thresholds.yaml) and the status of a criterion value.

Status of a value v against a limit L and warning level W (W = ``warn`` or
``warn_fraction * L``):

    OK             v < W
    WARN           W <= v < L
    ERROR          v >= L
    NO_LIMIT       the table has no limit for the criterion
    NOT_EVALUATED  there is no value (for example NIC without T1/OC accelerations)

``StatusLevel.diagnostic_level`` maps the levels onto diagnostic_msgs/DiagnosticStatus
(OK 0, WARN 1, ERROR 2, STALE 3 for NOT_EVALUATED; NO_LIMIT reports OK).
"""

import enum
import functools
import sys
from dataclasses import dataclass
from pathlib import Path

from enm2d_ros.core.errors import ParameterError
from enm2d_ros.core.yaml_io import finite_number, read_yaml

CRITERIA_WITH_THRESHOLDS = ('hic15', 'hic36', 'nkm', 'nic', 'nij')
"""Names a threshold table may define (nkm judges nkm_max, nij judges nij_max)."""

THRESHOLDS_FILE_NAME = 'criteria_thresholds.yaml'
FORMAT_NAME = 'enm2d_criteria_thresholds'
PROVENANCES = ('given', 'recalled')


class StatusLevel(enum.Enum):
    """Status of one criterion value against its threshold."""

    OK = 'OK'
    WARN = 'WARN'
    ERROR = 'ERROR'
    NO_LIMIT = 'NO_LIMIT'
    NOT_EVALUATED = 'NOT_EVALUATED'

    @property
    def diagnostic_level(self):
        """Return the diagnostic_msgs/DiagnosticStatus level byte value (0..3)."""
        return {'OK': 0, 'WARN': 1, 'ERROR': 2, 'NO_LIMIT': 0, 'NOT_EVALUATED': 3}[self.value]

    @property
    def severity(self):
        """Return an order for picking the worst level (NOT_EVALUATED and NO_LIMIT lowest)."""
        return {'NOT_EVALUATED': 0, 'NO_LIMIT': 0, 'OK': 1, 'WARN': 2, 'ERROR': 3}[self.value]


@dataclass(frozen=True)
class Threshold:
    """Limit of one criterion and where it comes from.

    Attributes
    ----------
    limit : float or None
        Value at and above which the status is ERROR (None: no limit).
    warn : float or None
        Value at and above which the status is WARN.
    unit : str
    provenance : str
        'given' or 'recalled' (see the YAML file's header).
    source : str
    note : str
    """

    limit: float | None
    warn: float | None
    unit: str
    provenance: str
    source: str
    note: str = ''

    def status(self, value):
        """Return the StatusLevel of ``value`` (None -> NOT_EVALUATED)."""
        if value is None:
            return StatusLevel.NOT_EVALUATED
        if self.limit is None:
            return StatusLevel.NO_LIMIT
        if value >= self.limit:
            return StatusLevel.ERROR
        if value >= self.warn:
            return StatusLevel.WARN
        return StatusLevel.OK


_NO_THRESHOLD = Threshold(None, None, '', '', 'no entry in the threshold table')


@dataclass(frozen=True)
class ThresholdTable:
    """All thresholds of one file.

    Attributes
    ----------
    path : str
        The file it was read from.
    warn_fraction : float
    thresholds : dict
        Criterion name -> Threshold.
    """

    path: str
    warn_fraction: float
    thresholds: dict

    def threshold(self, criterion):
        """Return the Threshold of ``criterion`` (one with no limit if the file has none)."""
        if criterion not in CRITERIA_WITH_THRESHOLDS:
            raise ParameterError(f'no criterion {criterion!r}; thresholds exist for '
                                 f'{", ".join(CRITERIA_WITH_THRESHOLDS)}')
        return self.thresholds.get(criterion, _NO_THRESHOLD)

    def status(self, criterion, value):
        """Return the StatusLevel of ``value`` for ``criterion``."""
        return self.threshold(criterion).status(value)


@functools.lru_cache(maxsize=1)
def default_thresholds_path():
    """Return the path of the package's criteria_thresholds.yaml.

    Looked up once per process (a sweep evaluates the criteria of thousands of runs, and
    the lookup resolves several paths). Looks in the source tree (``<repo>/config``) first,
    then in an installed share folder (``<prefix>/share/enm2d_ros/config``) above the
    package (colcon install) or under ``sys.prefix`` (pip install).
    """
    here = Path(__file__).resolve()
    installed = Path('share') / 'enm2d_ros' / 'config' / THRESHOLDS_FILE_NAME
    candidates = [here.parents[3] / 'config' / THRESHOLDS_FILE_NAME]
    candidates += [parent / installed for parent in here.parents[3:]]
    candidates.append(Path(sys.prefix) / installed)
    for candidate in candidates:
        if candidate.is_file():
            return str(candidate)
    raise ParameterError('criteria_thresholds.yaml not found; looked in '
                         + ', '.join(str(c) for c in candidates))


def load_thresholds(path=None):
    """Read and check a threshold table.

    Parameters
    ----------
    path : str or Path, optional
        The YAML file; the package's config/criteria_thresholds.yaml when None.

    Returns
    -------
    ThresholdTable
        Tables are cached per resolved path for the life of the process.
    """
    resolved = str(Path(path).resolve()) if path is not None else default_thresholds_path()
    return _load_cached(resolved)


@functools.lru_cache(maxsize=16)
def _load_cached(path):
    document = read_yaml(path, 'the threshold table')
    if not isinstance(document, dict):
        raise ParameterError(f'{path}: expected a mapping at the top level')
    if document.get('format') != FORMAT_NAME:
        raise ParameterError(f'{path}: field format must be {FORMAT_NAME!r}, '
                             f'got {document.get("format")!r}')
    warn_fraction = finite_number(path, 'warn_fraction', document.get('warn_fraction'))
    if not 0.0 < warn_fraction <= 1.0:
        raise ParameterError(f'{path}: warn_fraction must be in (0, 1], got {warn_fraction}')
    entries = document.get('criteria')
    if not isinstance(entries, dict):
        raise ParameterError(f'{path}: field criteria must be a mapping of criterion -> entry')
    thresholds = {}
    for name, entry in entries.items():
        if name not in CRITERIA_WITH_THRESHOLDS:
            raise ParameterError(f'{path}: criteria.{name} is not a known criterion; use '
                                 f'{", ".join(CRITERIA_WITH_THRESHOLDS)}')
        thresholds[name] = _threshold(path, name, entry, warn_fraction)
    return ThresholdTable(path=path, warn_fraction=warn_fraction, thresholds=thresholds)


def _threshold(path, name, entry, warn_fraction):
    where = f'criteria.{name}'
    if not isinstance(entry, dict):
        raise ParameterError(f'{path}: {where} must be a mapping')
    if 'limit' not in entry:
        raise ParameterError(f'{path}: {where}.limit is missing (use null for no limit)')
    source = entry.get('source')
    if not isinstance(source, str) or not source.strip():
        raise ParameterError(f'{path}: {where}.source is missing: every limit needs a source')
    provenance = entry.get('provenance')
    if provenance not in PROVENANCES:
        raise ParameterError(f'{path}: {where}.provenance must be one of '
                             f'{", ".join(PROVENANCES)}, got {provenance!r}')
    limit = entry['limit']
    if limit is None:
        return Threshold(None, None, str(entry.get('unit', '')), provenance, source.strip(),
                         str(entry.get('note', '')).strip())
    limit = finite_number(path, f'{where}.limit', limit)
    if limit <= 0.0:
        raise ParameterError(f'{path}: {where}.limit must be positive, got {limit}')
    warn = entry.get('warn')
    warn = limit * warn_fraction if warn is None else finite_number(path, f'{where}.warn', warn)
    if not 0.0 < warn <= limit:
        raise ParameterError(f'{path}: {where}.warn must be in (0, limit = {limit}], '
                             f'got {warn}')
    return Threshold(limit, warn, str(entry.get('unit', '')), provenance, source.strip(),
                     str(entry.get('note', '')).strip())


