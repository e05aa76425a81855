"""Offline evaluation: every criterion of a record, with its times and status.

``evaluate_criteria(inp, config)`` conditions the channels (J211 filters when enabled),
then computes HIC15, HIC36 (and the m/s^2 comparison value), Nkm, Nij and, when T1/OC
accelerations are present, NIC; each value gets a status from the threshold table.
``CriteriaReport.to_dict()`` has the stable keys of REPORT_KEYS.
"""

from dataclasses import dataclass, replace

import numpy as np
from scipy.integrate import cumulative_trapezoid

from enm2d_ros.core.conventions import STANDARD_GRAVITY_MPS2
from enm2d_ros.core.criteria.config import CriteriaConfig
from enm2d_ros.core.criteria.filters import cfc_filter
from enm2d_ros.core.criteria.hic import HicResult, head_resultant_g, hic_windows_checked
from enm2d_ros.core.criteria.inputs import CriteriaInput, check_block
from enm2d_ros.core.criteria.nic import (
    NicResult,
    nic_max,
    nic_series,
    relative_velocity_mps,
)
from enm2d_ros.core.criteria.nij import NIJ_CASES, NijResult, nij_result, nij_series
from enm2d_ros.core.criteria.nkm import NKM_CASES, NkmResult, nkm_result, nkm_series
from enm2d_ros.core.criteria.thresholds import (
    CRITERIA_WITH_THRESHOLDS,
    load_thresholds,
)
from enm2d_ros.core.criteria.validation import uniform_step_s
from enm2d_ros.core.errors import InputDataError

HIC_MPS2_FACTOR = STANDARD_GRAVITY_MPS2 ** 2.5
"""hic36_mps2_comparison = HIC36 * g^2.5: the same expression and window with a in m/s^2."""

REPORT_KEYS = (
    'hic15', 'hic15_t1_s', 'hic15_t2_s',
    'hic36', 'hic36_t1_s', 'hic36_t2_s',
    'hic36_mps2_comparison',
    'nfa', 'nfa_t_s', 'nea', 'nea_t_s', 'nfp', 'nfp_t_s', 'nep', 'nep_t_s',
    'nkm_max', 'nkm_max_case', 'nkm_max_t_s',
    'nic', 'nic_t_s', 'nic_window_end_s', 'nic_velocity_source',
    'nij_ntf', 'nij_ntf_t_s', 'nij_nte', 'nij_nte_t_s',
    'nij_ncf', 'nij_ncf_t_s', 'nij_nce', 'nij_nce_t_s',
    'nij_max', 'nij_max_case', 'nij_max_t_s',
    'hic15_status', 'hic36_status', 'nkm_status', 'nic_status', 'nij_status', 'status',
    'filtered',
)
"""Keys of CriteriaReport.to_dict(), in order. Times in s; None where not evaluated."""


@dataclass(frozen=True, eq=False)
class CriteriaSignals:
    """The conditioned signals the criteria were computed from (filtered when enabled).

    Attributes
    ----------
    t_s : ndarray
    head_resultant_g : ndarray
        Resultant head-CG acceleration, in g.
    fx_sae_n, fz_sae_n, my_sae_nm : ndarray
        Upper-neck loads on the head, SAE J211, in N and N*m.
    nkm, nkm_case : ndarray
        Nkm at each sample and its case index into NKM_CASES.
    nij, nij_case : ndarray
        Nij at each sample and its case index into NIJ_CASES.
    a_rel_mps2, v_rel_mps, nic_m2ps2 : ndarray or None
        NIC's relative acceleration, velocity and NIC itself (None without T1/OC data).
    """

    t_s: np.ndarray
    head_resultant_g: np.ndarray
    fx_sae_n: np.ndarray
    fz_sae_n: np.ndarray
    my_sae_nm: np.ndarray
    nkm: np.ndarray
    nkm_case: np.ndarray
    nij: np.ndarray
    nij_case: np.ndarray
    a_rel_mps2: np.ndarray | None
    v_rel_mps: np.ndarray | None
    nic_m2ps2: np.ndarray | None


@dataclass(frozen=True, eq=False)
class CriteriaReport:
    """Every criterion of one record.

    Attributes
    ----------
    hic15, hic36 : HicResult
        HIC with a in g (the standard definition).
    nkm : NkmResult
    nij : NijResult
    nic : NicResult or None
        None when the input has no T1/OC accelerations.
    status : dict
        Criterion ('hic15', 'hic36', 'nkm', 'nic', 'nij') -> StatusLevel.
    config : CriteriaConfig
    signals : CriteriaSignals
    """

    hic15: HicResult
    hic36: HicResult
    nkm: NkmResult
    nij: NijResult
    nic: NicResult | None
    status: dict
    config: CriteriaConfig
    signals: CriteriaSignals

    @property
    def hic36_mps2_comparison(self):
        """Return the HIC36 expression with a in m/s^2 (HIC36 * g^2.5).

        A comparison value for the paper's Table 6, which appears to use m/s^2; it is not
        HIC and has no status.
        """
        return self.hic36.value * HIC_MPS2_FACTOR

    @property
    def filtered(self):
        """Return whether the J211 filters were applied (the config's filter_enabled)."""
        return self.config.filter_enabled

    @property
    def overall_status(self):
        """Return the worst StatusLevel of all criteria."""
        return max(self.status.values(), key=lambda level: level.severity)

    def to_dict(self):
        """Return a flat dict with the keys of REPORT_KEYS (JSON-ready: floats, str, None)."""
        out = {
            'hic15': self.hic15.value, 'hic15_t1_s': self.hic15.t1_s,
            'hic15_t2_s': self.hic15.t2_s,
            'hic36': self.hic36.value, 'hic36_t1_s': self.hic36.t1_s,
            'hic36_t2_s': self.hic36.t2_s,
            'hic36_mps2_comparison': self.hic36_mps2_comparison,
        }
        for name in NKM_CASES:
            peak = self.nkm.case(name)
            out[name] = peak.value
            out[f'{name}_t_s'] = peak.t_s
        out['nkm_max'] = self.nkm.max_value
        out['nkm_max_case'] = self.nkm.max_case
        out['nkm_max_t_s'] = self.nkm.case(self.nkm.max_case).t_s
        nic = self.nic
        out['nic'] = None if nic is None else nic.value
        out['nic_t_s'] = None if nic is None else nic.t_s
        out['nic_window_end_s'] = None if nic is None else nic.window_end_s
        out['nic_velocity_source'] = None if nic is None else nic.velocity_source
        for name in NIJ_CASES:
            peak = self.nij.case(name)
            out[f'nij_{name}'] = peak.value
            out[f'nij_{name}_t_s'] = peak.t_s
        out['nij_max'] = self.nij.max_value
        out['nij_max_case'] = self.nij.max_case
        out['nij_max_t_s'] = self.nij.case(self.nij.max_case).t_s
        for criterion in CRITERIA_WITH_THRESHOLDS:
            out[f'{criterion}_status'] = self.status[criterion].value
        out['status'] = self.overall_status.value
        out['filtered'] = self.filtered
        return {key: out[key] for key in REPORT_KEYS}


def evaluate_criteria(inp, config=CriteriaConfig()):
    """Evaluate every criterion of one record.

    Parameters
    ----------
    inp : CriteriaInput
    config : CriteriaConfig

    Returns
    -------
    CriteriaReport
    """
    channels = conditioned_channels(inp, config)
    block = {name: values[np.newaxis] for name, values in channels.items()}
    return _evaluate(inp.t_s, block, config, (config.nic_contact_time_s,))[0]


def evaluate_criteria_many(t_s, data, channels, config=CriteriaConfig(),
                           nic_contact_times_s=None):
    """Evaluate every criterion of several records on one time base (a sweep chunk's runs).

    Equal, bit for bit, to ``evaluate_criteria`` of each record's CriteriaInput (tested):
    the element-wise steps and the cumulative integrals run on all records at once (row by
    row the same arithmetic), the window searches and peaks record by record. What a
    record costs besides them (the checks, the calls) is paid once per block.

    Parameters
    ----------
    t_s : array_like
        Sample times, in s, shared by every record.
    data : array_like
        Samples, shape (records, samples, channels): ``simulate_many``'s BatchResult.data.
    channels : sequence of str
        Simulator column names of the last axis (BatchResult.channels): REQUIRED_COLUMNS
        but time_s, OPTIONAL_COLUMNS when present; any other is ignored.
    config : CriteriaConfig
    nic_contact_times_s : sequence of float or None, optional
        Each record's head-restraint contact time ending its NIC window (None: the
        config's ``nic_contact_time_s``); default: the config's for every record.

    Returns
    -------
    list of CriteriaReport
        One per record, in order. Their signals are rows of block-wide arrays (views of
        ``data`` among them): a report kept keeps the block's memory.

    Raises
    ------
    InputDataError
        A check of CriteriaInput fails for a record (the message names the record's row).
    """
    t, block = check_block(t_s, data, channels)
    n_records = next(iter(block.values())).shape[0]
    times = ([config.nic_contact_time_s] * n_records if nic_contact_times_s is None
             else [config.nic_contact_time_s if c is None else c for c in nic_contact_times_s])
    if len(times) != n_records:
        raise InputDataError(f'nic_contact_times_s has {len(times)} values for {n_records} '
                             'records')
    if config.filter_enabled:   # the filters are designed per record: record by record
        return [evaluate_criteria(CriteriaInput(t, **{f: x[m] for f, x in block.items()}),
                                  replace(config, nic_contact_time_s=times[m]))
                for m in range(n_records)]
    return _evaluate(t, block, config, times)


def _evaluate(t, block, config, nic_contact_times_s):
    """Return the CriteriaReports of ``block`` (checked field -> (records, samples))."""
    thresholds = load_thresholds(config.thresholds_path)
    head_g = head_resultant_g(block['head_ax_mps2'], block['head_az_mps2'])
    if not np.isfinite(head_g).all():     # finite components near 1e308 overflow in hypot
        m, i = (int(k) for k in np.argwhere(~np.isfinite(head_g))[0])
        raise InputDataError(f'record {m}: the resultant head acceleration overflows at sample '
                             f'{i} (t = {t[i]:.9g} s)')
    cum_g = cumulative_trapezoid(head_g, t, axis=-1, initial=0.0)
    nic_part = _nic_series(t, block, config)
    windows_s = (config.hic15_window_s, config.hic36_window_s)
    reports = []
    for m, contact_time_s in enumerate(nic_contact_times_s):
        hic15, hic36 = hic_windows_checked(t, head_g[m], windows_s, cum_g_s=cum_g[m])
        fx, fz, my = block['fx_sae_n'][m], block['fz_sae_n'][m], block['my_sae_nm'][m]
        nkm_values, nkm_case = nkm_series(fx, my, config.nkm_intercepts)
        nkm = nkm_result(t, nkm_values, nkm_case)
        nij_values, nij_case = nij_series(fz, my, config.nij_intercepts)
        nij = nij_result(t, nij_values, nij_case)
        if nic_part is None:
            nic, a_rel, v_rel, nic_values = None, None, None, None
        else:
            a_rel, v_rel, nic_values = (series[m] for series in nic_part)
            nic = nic_max(t, nic_values, window_s=config.nic_window_s,
                          contact_time_s=contact_time_s,
                          velocity_source=config.nic_velocity_source)
        status = {
            'hic15': thresholds.status('hic15', hic15.value),
            'hic36': thresholds.status('hic36', hic36.value),
            'nkm': thresholds.status('nkm', nkm.max_value),
            'nic': thresholds.status('nic', None if nic is None else nic.value),
            'nij': thresholds.status('nij', nij.max_value),
        }
        signals = CriteriaSignals(t, head_g[m], fx, fz, my, nkm_values, nkm_case, nij_values,
                                  nij_case, a_rel, v_rel, nic_values)
        reports.append(CriteriaReport(
            hic15=hic15, hic36=hic36, nkm=nkm, nij=nij, nic=nic, status=status,
            config=config if contact_time_s == config.nic_contact_time_s
            else replace(config, nic_contact_time_s=contact_time_s), signals=signals))
    return reports


def _nic_series(t, block, config):
    """NIC's (a_rel, v_rel, NIC) of every record, or None without T1/OC accelerations."""
    if 't1_ax_mps2' not in block:
        return None
    a_rel = block['t1_ax_mps2'] - block['oc_ax_mps2']
    if config.nic_velocity_source == 'given':
        if 't1_vx_mps' not in block:
            raise InputDataError('nic_velocity_source is "given" but the input has no '
                                 't1_vx_mps / oc_vx_mps columns')
        v_rel = block['t1_vx_mps'] - block['oc_vx_mps']
    else:
        v_rel = relative_velocity_mps(t, a_rel)
    return a_rel, v_rel, nic_series(a_rel, v_rel)


FILTER_GROUP_OF_CHANNEL = {
    'head_ax_mps2': 'head_accel_cfc', 'head_az_mps2': 'head_accel_cfc',
    'fx_sae_n': 'neck_force_cfc', 'fz_sae_n': 'neck_force_cfc', 'my_sae_nm': 'neck_moment_cfc',
    't1_ax_mps2': 'nic_accel_cfc', 'oc_ax_mps2': 'nic_accel_cfc',
    't1_vx_mps': 'nic_velocity_cfc', 'oc_vx_mps': 'nic_velocity_cfc',
    'head_vx_mps': 'head_velocity_cfc',
}
"""CriteriaInput field -> the ChannelFilterClasses field that sets its class."""


def conditioned_channels(inp, config):
    """Return the input's channels as the criteria use them: J211-filtered when enabled.

    Channels of the same class are filtered together, in one call.

    Parameters
    ----------
    inp : CriteriaInput
    config : CriteriaConfig

    Returns
    -------
    dict
        CriteriaInput field name -> ndarray, for every channel present.
    """
    present = {name: getattr(inp, name) for name in FILTER_GROUP_OF_CHANNEL
               if getattr(inp, name) is not None}
    if not config.filter_enabled:
        return present
    rate_hz = 1.0 / uniform_step_s(inp.t_s)
    by_class = {}
    for name in present:
        cfc = getattr(config.filter_classes, FILTER_GROUP_OF_CHANNEL[name])
        by_class.setdefault(cfc, []).append(name)
    out = {}
    for cfc, names in by_class.items():
        if cfc is None:
            out.update((name, present[name]) for name in names)
            continue
        filtered = cfc_filter(np.vstack([present[name] for name in names]), cfc, rate_hz,
                              config.filter_pad_s)
        out.update(zip(names, filtered))
    return out
