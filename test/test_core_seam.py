"""The force-element seam: the layout table, and outputs equal to the core before it.

test/data/core_seam_reference.npz holds simulate / simulate_many / Stepper outputs of V1 and
V5B (rad and deg; one case with preload and a head wrench) computed by the core *before* it
was split into force elements (tools/make_seam_reference.py, commit caca7d1). Without a
restraint every value must be the same to rounding: within 1e-12 of each channel's peak.
On the machine that made the reference the values were equal bit for bit; on another CPU
they differ in their last bits (numba compiles for the host CPU and glibc picks its
sin/cos/exp by CPU features; seen on an AMD EPYC: 3.7e-14 of a channel's peak at most), so
an exact comparison would test the CPU, not the code. A change of the model, of the
equations or of the integration moves the outputs by far more than 1e-12.
"""

import os

import numpy as np
import pytest

from enm2d_ros.core import dynamics, layout
from enm2d_ros.core.outputs import CHANNEL_INDEX, CHANNELS, DYNAMIC_CHANNELS
from enm2d_ros.core.parameters import load_model
from enm2d_ros.core.pulses import lab_standin_pulse
from enm2d_ros.core.simulate import Stepper, simulate, simulate_many
from enm2d_ros.core.t1_motion import SeatRideMotion

HERE = os.path.dirname(__file__)
MODELS = os.path.join(HERE, '..', 'config', 'models')
REFERENCE = os.path.join(HERE, 'data', 'core_seam_reference.npz')
LAB = SeatRideMotion(lab_standin_pulse())
T_END_S = 0.12
DT_OUT_S = 0.004
CASES = (('v1', 'rad', False, None), ('v1', 'deg', False, None),
         ('v5b', 'rad', True, (4.0, -2.0, 0.3)), ('v5b', 'deg', False, None))
BATCH_CHANNELS = ('head_angle_rad', 'oc_x_m', 'oc_z_m')


@pytest.fixture(scope='module')
def reference():
    with np.load(REFERENCE) as data:
        return {key: data[key] for key in data.files}


REFERENCE_RTOL = 1e-12
"""Largest difference from the reference, as a fraction of each channel's peak."""


def _assert_as_reference(actual, expected, what):
    """Equal to rounding: within REFERENCE_RTOL of each channel's peak (last axis)."""
    assert actual.shape == expected.shape, what
    axes = tuple(range(expected.ndim - 1))
    scale = np.max(np.abs(expected), axis=axes, keepdims=True)
    excess = np.abs(actual - expected) - REFERENCE_RTOL * scale
    assert not (excess > 0.0).any(), (
        f'{what}: {np.count_nonzero(excess > 0.0)} values differ from the reference by more '
        f"than {REFERENCE_RTOL:g} of their channel's peak, first at index "
        f'{np.unravel_index(np.argmax(excess > 0.0), excess.shape)}')


def _old_columns(reference):
    """Columns of the reference rows in the current channel table (same names)."""
    old = list(reference['channels'])
    return [CHANNEL_INDEX[name] for name in old]


def test_channel_order_kept_and_contact_appended(reference):
    old = tuple(reference['channels'])
    assert CHANNELS[:len(old)] == old
    assert CHANNELS[len(old):] == ('contact_fn_n', 'contact_ft_n', 'contact_penetration_m',
                                   'contact_active', 'contact_x_m', 'contact_z_m',
                                   'energy_contact_j', 'contact_fx_n', 'contact_fz_n',
                                   'contact_my_nm')


def test_layout_has_no_overlap_and_fills_the_arrays():
    """Every parameter, channel and state gets its own slot; nothing is left unassigned."""
    taken = set()
    for spec in layout.specs():
        for p in spec.params:
            start = layout.param(spec, p.name)
            cells = set(range(start, start + p.size))
            assert not cells & taken, (spec.name, p.name)
            taken |= cells
    assert taken == set(range(dynamics.P_SIZE))
    columns = [layout.slot(spec, c.name) for spec in layout.specs() for c in spec.channels]
    assert sorted(columns + [layout.TIME_SLOT]) == list(range(len(CHANNELS)))
    assert [CHANNELS[layout.slot(spec, c.name)] for spec in layout.specs()
            for c in spec.channels] == list(CHANNELS[1:])
    assert 'oc_fx_sae_n' in DYNAMIC_CHANNELS and 'oc_x_m' not in DYNAMIC_CHANNELS


@pytest.mark.parametrize('name, unit, preload, wrench', CASES)
def test_outputs_equal_the_core_before_the_seam_to_rounding(reference, name, unit, preload,
                                                             wrench):
    mdl = load_model(os.path.join(MODELS, f'{name}.yaml'), spring_angle_unit=unit,
                     preload=preload)
    key = f'{name}_{unit}' + ('_preload_wrench' if preload else '')
    cols = _old_columns(reference)
    res = simulate(mdl, LAB, T_END_S, DT_OUT_S, head_wrench=wrench)
    _assert_as_reference(res.data[:, cols], reference[f'{key}/simulate'], 'simulate')
    assert not res['contact_active'].any() and not res['contact_fn_n'].any()
    batch = simulate_many([mdl, mdl.with_values({'C_C0/C1': 2.5})], LAB, T_END_S, DT_OUT_S,
                          dt_s=1e-3, channels=BATCH_CHANNELS, head_wrench=wrench)
    _assert_as_reference(batch.data, reference[f'{key}/batch_kinematic'], 'batch kinematic')
    loads = simulate_many([mdl], LAB, T_END_S, DT_OUT_S, dt_s=2e-3, head_wrench=wrench)
    _assert_as_reference(loads.data[:, :, cols], reference[f'{key}/batch_all'], 'batch all')
    stepper = Stepper(mdl, dt_max_s=0.25e-3)
    s = res.input_samples
    w = res.input_wrench
    rows = [stepper.reset(0.0, s[0, :3], s[0, 3:6], s[0, 6:], w[0])]
    for k in range(1, res.input_t_s.shape[0]):
        rows.append(stepper.advance(res.input_t_s[k], s[k, :3], s[k, 3:6], s[k, 6:],
                                    w[k - 1]))
    _assert_as_reference(np.array(rows)[:, cols], reference[f'{key}/stepper'], 'Stepper')
