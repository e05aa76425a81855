"""The results folder of a sweep: Parquet parts, the study, the design and the provenance.

::

    DIR/study.yaml          the study file as it was given (a resume must match it)
    DIR/provenance.json     package and library versions, file hashes, seed, design size
    DIR/design.parquet      the run table (run_id and every factor)
    DIR/parts/chunk-NNNNNN.parquet   one part per chunk, written atomically

A part appears under its final name only complete (written to a temporary name in the same
folder, flushed, then ``os.replace``d), so the chunks present are the chunks done: a rerun
computes the others. Every part has the same schema (:func:`result_schema`): ``run_id``,
``chunk``, one column per factor (named by its key), ``ok``, ``failure_reason``,
``failure_time_s``, the head-restraint contact (:data:`CONTACT_KEYS`) and every key of
``REPORT_KEYS`` (null where a run failed).
"""

import datetime
import hashlib
import io
import json
import os
import platform

import pyarrow as pa
import pyarrow.parquet as pq

from enm2d_ros import __version__
from enm2d_ros.core.criteria import REPORT_KEYS
from enm2d_ros.core.errors import InputDataError

PARTS_DIR = 'parts'
STUDY_FILE = 'study.yaml'
PROVENANCE_FILE = 'provenance.json'
DESIGN_FILE = 'design.parquet'
_PART_FORMAT = 'chunk-{:06d}.parquet'
_ARROW_TYPES = {'float64': pa.float64(), 'bool': pa.bool_(), 'string': pa.string()}
CONTACT_KEYS = ('contact_start_s', 'contact_end_s', 'contact_fn_max_n')
"""Row columns of the head-restraint contact: T-HRC(start) and T-HRC(end) of the first
contact phase (core/criteria/rear_impact.head_restraint_contact; the NIC window ends at
contact_end_s), and the largest normal force of the run, N. Null without contact."""
LIBRARIES = ('numpy', 'scipy', 'numba', 'dask', 'distributed', 'pyarrow', 'SALib')


def criterion_type(key):
    """Return the Arrow type of a REPORT_KEYS column."""
    if key == 'filtered':
        return pa.bool_()
    if key == 'status' or key.endswith(('_status', '_case', '_source')):
        return pa.string()
    return pa.float64()


def result_schema(factors):
    """Return the schema of every part for the study's ``factors``."""
    fields = [pa.field('run_id', pa.int64()), pa.field('chunk', pa.int64())]
    fields += [pa.field(f.key, _ARROW_TYPES[f.arrow_type]) for f in factors]
    fields += [pa.field('ok', pa.bool_()), pa.field('failure_reason', pa.string()),
               pa.field('failure_time_s', pa.float64())]
    fields += [pa.field(key, pa.float64()) for key in CONTACT_KEYS]
    fields += [pa.field(key, criterion_type(key)) for key in REPORT_KEYS]
    return pa.schema(fields)


def table_to_parquet_bytes(table):
    """Return ``table`` as the bytes of one Parquet file (what a worker sends back)."""
    sink = io.BytesIO()
    pq.write_table(table, sink, compression='zstd')
    return sink.getvalue()


def _atomic_write(path, data):
    folder = os.path.dirname(path)
    tmp = os.path.join(folder, f'.{os.path.basename(path)}.{os.getpid()}.tmp')
    with open(tmp, 'wb') as stream:
        stream.write(data)
        stream.flush()
        os.fsync(stream.fileno())
    os.replace(tmp, path)


def file_sha256(path):
    """Return the SHA-256 hex digest of a file."""
    digest = hashlib.sha256()
    with open(path, 'rb') as stream:
        for block in iter(lambda: stream.read(1 << 16), b''):
            digest.update(block)
    return digest.hexdigest()


def _library_versions():
    from importlib import metadata

    versions = {}
    for name in LIBRARIES:
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            versions[name] = None
    return versions


def provenance(study, design):
    """Return the provenance record of a study run (JSON-ready)."""
    files = {'model': study.model_path, 'restraint': study.restraint_path,
             'active_restraint': study.active_restraint_path, 'seat': study.seat_path,
             'thresholds': study.criteria.thresholds_path}
    return {
        'study': study.name,
        'study_path': study.path,
        'enm2d_ros_version': __version__,
        'libraries': _library_versions(),
        'python': platform.python_version(),
        'files': {role: {'path': path, 'sha256': file_sha256(path)}
                  for role, path in files.items() if path is not None},
        'design': {'kind': study.design.kind, 'seed': study.design.seed,
                   'runs': study.design.runs, 'base_runs': study.design.base_runs,
                   'n_runs': design.n_runs, 'factors': list(study.factor_keys)},
        'chunk_size': study.chunk_size,
        'created_utc': datetime.datetime.now(datetime.timezone.utc).isoformat(
            timespec='seconds'),
    }


class ResultStore:
    """The results folder ``out_dir`` of one study (see the module docstring)."""

    def __init__(self, out_dir):
        self.out_dir = os.fspath(out_dir)
        self.parts_dir = os.path.join(self.out_dir, PARTS_DIR)

    def part_path(self, chunk):
        """Return the path of chunk ``chunk``'s part."""
        return os.path.join(self.parts_dir, _PART_FORMAT.format(chunk))

    def open(self, study, design):
        """Create the folder for ``study``, or check that it holds this same study.

        Raises
        ------
        InputDataError
            The folder holds another study, another design size or a changed model file.
        """
        os.makedirs(self.parts_dir, exist_ok=True)
        for name in os.listdir(self.parts_dir):
            if name.startswith('.') and name.endswith('.tmp'):
                os.remove(os.path.join(self.parts_dir, name))   # an interrupted write
        study_path = os.path.join(self.out_dir, STUDY_FILE)
        record = provenance(study, design)
        if os.path.exists(study_path):
            with open(study_path, encoding='utf-8') as stream:
                if stream.read() != study.text:
                    raise InputDataError(f'{self.out_dir} holds the results of a different '
                                         f'study file ({study_path}); give a new --out '
                                         'folder, or the same study to resume')
            self._check_same(record)
            return
        _atomic_write(os.path.join(self.out_dir, DESIGN_FILE), table_to_parquet_bytes(
            design_table(design, study.factors)))
        _atomic_write(os.path.join(self.out_dir, PROVENANCE_FILE),
                      json.dumps(record, indent=2).encode())
        _atomic_write(study_path, study.text.encode())

    def _check_same(self, record):
        old = self.provenance()
        for key in ('design', 'chunk_size'):
            if old.get(key) != record[key]:
                raise InputDataError(f'{self.out_dir}: {PROVENANCE_FILE} has {key} '
                                     f'{old.get(key)!r}, this run {record[key]!r}')
        for role, entry in record['files'].items():
            before = old.get('files', {}).get(role, {}).get('sha256')
            if before != entry['sha256']:
                raise InputDataError(f'{self.out_dir}: the {role} file {entry["path"]} '
                                     'changed since the study started (sha256 differs); '
                                     'give a new --out folder')

    def provenance(self):
        """Return the stored provenance record."""
        with open(os.path.join(self.out_dir, PROVENANCE_FILE), encoding='utf-8') as stream:
            return json.load(stream)

    def study_path(self):
        """Return the path of the stored study file."""
        return os.path.join(self.out_dir, STUDY_FILE)

    def done_chunks(self):
        """Return the set of chunk indices whose part is present."""
        if not os.path.isdir(self.parts_dir):
            return set()
        done = set()
        for name in os.listdir(self.parts_dir):
            if name.startswith('chunk-') and name.endswith('.parquet'):
                done.add(int(name[len('chunk-'):-len('.parquet')]))
        return done

    def write_part(self, chunk, data):
        """Write chunk ``chunk``'s Parquet bytes under its final name, atomically."""
        _atomic_write(self.part_path(chunk), data)

    def read_results(self):
        """Return every part as one Arrow table, sorted by run_id.

        Raises
        ------
        InputDataError
            No part, or a run_id present twice.
        """
        chunks = sorted(self.done_chunks())
        if not chunks:
            raise InputDataError(f'{self.out_dir}: no results (no {PARTS_DIR}/chunk-*.parquet)')
        table = pa.concat_tables([pq.read_table(self.part_path(c)) for c in chunks])
        table = table.sort_by('run_id')
        ids = table.column('run_id').to_numpy()
        if ids.size > 1 and (ids[1:] == ids[:-1]).any():
            raise InputDataError(f'{self.out_dir}: a run_id appears twice in the parts')
        return table


def design_table(design, factors):
    """Return the design as an Arrow table (run_id and one column per factor)."""
    columns = {'run_id': pa.array(range(design.n_runs), pa.int64())}
    for factor in factors:
        columns[factor.key] = pa.array(design.columns[factor.key].tolist(),
                                       _ARROW_TYPES[factor.arrow_type])
    return pa.table(columns)
