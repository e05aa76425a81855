"""Injury criteria for the ENM-2D outputs: HIC, Nkm, NIC, Nij, seat tests, J211 filters.

Offline: build a :class:`CriteriaInput` (SI arrays; ``from_columns`` / ``from_result`` /
:func:`read_criteria_csv`), then ``evaluate_criteria(inp, CriteriaConfig()) ->
CriteriaReport`` and ``report.to_dict()`` (keys in :data:`REPORT_KEYS`).
Online: :class:`StreamingCriteria` (``update`` per sample, ``finalize`` = the offline
report). Conventions: conventions.py (SAE J211 upper-neck load on the head); the
definitions, defaults and their sources are in docs/criteria.md.
"""

from enm2d_ros.core.criteria.config import ChannelFilterClasses, CriteriaConfig
from enm2d_ros.core.criteria.csv_input import read_criteria_csv
from enm2d_ros.core.criteria.evaluate import (
    HIC_MPS2_FACTOR,
    REPORT_KEYS,
    CriteriaReport,
    CriteriaSignals,
    evaluate_criteria,
    evaluate_criteria_many,
)
from enm2d_ros.core.criteria.filters import (
    J211_CHANNEL_CLASSES,
    cfc_design_frequency_hz,
    cfc_filter,
    cfc_sos,
)
from enm2d_ros.core.criteria.hic import HicResult, head_resultant_g, hic, hic_windows
from enm2d_ros.core.criteria.inputs import CriteriaInput
from enm2d_ros.core.criteria.nic import NicResult, nic
from enm2d_ros.core.criteria.nij import NIJ_CASES, NijIntercepts, NijResult, nij
from enm2d_ros.core.criteria.nkm import NKM_CASES, NkmIntercepts, NkmResult, nkm
from enm2d_ros.core.criteria.quadrants import CasePeak
from enm2d_ros.core.criteria.rear_impact import (
    REAR_IMPACT_FILTER_CLASSES,
    REAR_IMPACT_KEYS,
    ContactWindow,
    RearImpactReport,
    evaluate_rear_impact,
    head_restraint_contact,
    rear_impact_config,
)
from enm2d_ros.core.criteria.streaming import StreamingCriteria
from enm2d_ros.core.criteria.thresholds import (
    StatusLevel,
    Threshold,
    ThresholdTable,
    load_thresholds,
)

__all__ = [
    'CasePeak', 'cfc_design_frequency_hz', 'ContactWindow', 'evaluate_rear_impact',
    'head_restraint_contact', 'REAR_IMPACT_FILTER_CLASSES', 'REAR_IMPACT_KEYS',
    'rear_impact_config', 'RearImpactReport', 'cfc_filter', 'cfc_sos', 'ChannelFilterClasses',
    'CriteriaConfig', 'CriteriaInput', 'CriteriaReport', 'CriteriaSignals',
    'evaluate_criteria', 'evaluate_criteria_many', 'head_resultant_g', 'hic',
    'HIC_MPS2_FACTOR', 'hic_windows',
    'HicResult', 'J211_CHANNEL_CLASSES', 'load_thresholds', 'nic', 'NicResult', 'nij',
    'NIJ_CASES', 'NijIntercepts', 'NijResult', 'nkm', 'NKM_CASES', 'NkmIntercepts',
    'NkmResult', 'read_criteria_csv', 'REPORT_KEYS', 'StatusLevel', 'StreamingCriteria',
    'Threshold', 'ThresholdTable',
]
