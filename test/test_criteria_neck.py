"""Nkm and Nij: the four exclusive cases, their maxima and times, the sign conventions."""

import numpy as np
import pytest

from enm2d_ros.core.conventions import model_to_sae_upper_neck
from enm2d_ros.core.criteria import NijIntercepts, NkmIntercepts, nij, nkm
from enm2d_ros.core.errors import InputDataError, ParameterError

T = np.arange(1001) * 1e-4
SHAPE = np.sin(np.pi * T / 0.1)  # one positive half-sine, peak at 50 ms
PEAK_T_S = T[500]


@pytest.mark.parametrize('fx_n, my_nm, case, expected', [
    (400.0, 0.0, 'nfa', 400.0 / 845.0),             # pure anterior shear (My = 0 -> flexion)
    (-400.0, 0.0, 'nfp', 400.0 / 845.0),            # pure posterior shear
    (0.0, 30.0, 'nfa', 30.0 / 88.1),                # pure flexion (Fx = 0 -> anterior)
    (0.0, -20.0, 'nea', 20.0 / 47.5),               # pure extension
    (300.0, 40.0, 'nfa', 300.0 / 845.0 + 40.0 / 88.1),
    (300.0, -20.0, 'nea', 300.0 / 845.0 + 20.0 / 47.5),
    (-300.0, 40.0, 'nfp', 300.0 / 845.0 + 40.0 / 88.1),
    (-300.0, -20.0, 'nep', 300.0 / 845.0 + 20.0 / 47.5),
])
def test_nkm_single_quadrant_loads(fx_n, my_nm, case, expected):
    result = nkm(T, fx_n * SHAPE, my_nm * SHAPE)
    assert result.case(case).value == pytest.approx(expected, rel=1e-12)
    assert result.case(case).t_s == PEAK_T_S
    assert (result.max_value, result.max_case) == (result.case(case).value, case)
    for other in {'nfa', 'nea', 'nfp', 'nep'} - {case}:
        # Away from the pulse the loads are 0, which counts as anterior and flexion.
        expected_other = 0.0
        assert result.case(other).value == expected_other
        if other != 'nfa':
            assert result.case(other).t_s is None


def test_nkm_cases_are_exclusive_and_keep_their_own_times():
    # Anterior shear + flexion first (peak 20 ms), posterior shear + extension later (70 ms).
    first = np.exp(-0.5 * ((T - 0.02) / 0.004) ** 2)
    second = np.exp(-0.5 * ((T - 0.07) / 0.004) ** 2)
    fx = 500.0 * first - 200.0 * second
    my = 20.0 * first - 30.0 * second
    result = nkm(T, fx, my)
    assert result.nfa.value == pytest.approx(500 / 845 + 20 / 88.1, rel=1e-9)
    assert result.nfa.t_s == pytest.approx(0.02, abs=1e-12)
    assert result.nep.value == pytest.approx(200 / 845 + 30 / 47.5, rel=1e-9)
    assert result.nep.t_s == pytest.approx(0.07, abs=1e-12)
    assert result.max_case == 'nep'
    assert result.max_value == result.nep.value
    # Between the pulses the tails overlap (Fx > 0 while My < 0): a tiny nea, no nfp.
    assert 0.0 < result.nea.value < 1e-6
    assert result.nfp.value == 0.0 and result.nfp.t_s is None


def test_early_rear_impact_the_neck_pulls_the_head_forward_giving_anterior_shear():
    # Torso pushed forward, head lagging: the only horizontal force on the head is the neck's,
    # so the head's forward acceleration comes from the neck pulling it forward. Model frame
    # (head upright, head frame = global frame): fx_model = m * a_head_x > 0 on the head.
    head_mass_kg = 4.5
    head_ax_mps2 = 6.0 * 9.81 * np.clip(np.sin(np.pi * T / 0.06), 0.0, None)
    fz_model_n = head_mass_kg * 9.81 * np.ones_like(T)      # the neck holds the head up
    my_model_nm = np.zeros_like(T)
    fx_sae, fz_sae, my_sae = model_to_sae_upper_neck(head_mass_kg * head_ax_mps2, fz_model_n,
                                                     my_model_nm)
    assert np.all(fx_sae >= 0.0) and fx_sae.max() > 0.0
    assert np.all(fz_sae < 0.0)   # holding the head up is compression in SAE
    result = nkm(T, fx_sae, my_sae)
    assert result.max_case in ('nfa', 'nea')
    assert result.nfp.value == 0.0 and result.nep.value == 0.0
    assert result.nfa.value == pytest.approx(head_mass_kg * head_ax_mps2.max() / 845.0,
                                             rel=1e-12)


def test_model_frame_flexion_maps_to_nkm_flexion():
    # Head in flexion: the neck resists with a chin-up moment on the head, negative in the
    # model's flexion-positive sense; SAE calls that load flexion (+).
    fx_sae, _fz, my_sae = model_to_sae_upper_neck(np.zeros_like(T), np.zeros_like(T),
                                                  -25.0 * SHAPE)
    result = nkm(T, fx_sae, my_sae)
    assert result.nfa.value == pytest.approx(25.0 / 88.1, rel=1e-12)
    assert result.nea.value == 0.0


def test_nkm_custom_intercepts():
    intercepts = NkmIntercepts(shear_anterior_n=500.0, shear_posterior_n=-400.0,
                               moment_flexion_nm=50.0, moment_extension_nm=-25.0)
    result = nkm(T, -100.0 * SHAPE, -10.0 * SHAPE, intercepts)
    assert result.nep.value == pytest.approx(100 / 400 + 10 / 25, rel=1e-12)


@pytest.mark.parametrize('field, value', [
    ('shear_anterior_n', -845.0), ('shear_posterior_n', 845.0), ('moment_flexion_nm', 0.0),
    ('moment_extension_nm', 47.5), ('moment_flexion_nm', np.nan),
])
def test_nkm_intercepts_with_the_wrong_sign_are_rejected(field, value):
    with pytest.raises(ParameterError, match=f'NkmIntercepts.{field}'):
        NkmIntercepts(**{field: value})


@pytest.mark.parametrize('fz_n, my_nm, case, expected', [
    (3000.0, 0.0, 'ntf', 3000.0 / 6806.0),          # pure tension (My = 0 -> flexion)
    (-3000.0, 0.0, 'ncf', 3000.0 / 6160.0),         # pure compression
    (0.0, 100.0, 'ntf', 100.0 / 310.0),             # pure flexion (Fz = 0 -> tension)
    (0.0, -60.0, 'nte', 60.0 / 135.0),              # pure extension
    (2000.0, -60.0, 'nte', 2000.0 / 6806.0 + 60.0 / 135.0),
    (-2000.0, 100.0, 'ncf', 2000.0 / 6160.0 + 100.0 / 310.0),
    (-2000.0, -60.0, 'nce', 2000.0 / 6160.0 + 60.0 / 135.0),
])
def test_nij_single_quadrant_loads(fz_n, my_nm, case, expected):
    result = nij(T, fz_n * SHAPE, my_nm * SHAPE)
    assert result.case(case).value == pytest.approx(expected, rel=1e-12)
    assert result.case(case).t_s == PEAK_T_S
    assert result.max_case == case
    for other in {'ntf', 'nte', 'ncf', 'nce'} - {case, 'ntf'}:
        assert result.case(other).value == 0.0
        assert result.case(other).t_s is None


def test_nij_fmvss_intercepts_are_the_default():
    assert NijIntercepts() == NijIntercepts(6806.0, -6160.0, 310.0, -135.0)


def test_nkm_rejects_mismatched_lengths():
    with pytest.raises(InputDataError, match='my_sae_nm has 10 samples but the time base has'):
        nkm(T, SHAPE, SHAPE[:10])


def test_loads_of_unequal_length_are_rejected():
    """The one-pass case kernel reads y[i] for every x[i]: unequal loads are refused first."""
    from enm2d_ros.core.criteria.nkm import nkm_series
    with pytest.raises(InputDataError, match=r'one value per sample each, got shapes \(5,\) '
                                             r'and \(4,\)'):
        nkm_series(np.ones(5), np.ones(4))
