"""Power/force analysis (YT ch. 2) and the decoupling report (YT ch. 6)."""
from __future__ import annotations

import numpy as np
import pytest

from ddarm_description import ArmModel, decoupling_residuals, load_arm
from ddarm_tools.design import decoupling as dec
from ddarm_tools.design import power as pw
from ddarm_tools.design.analyses import DECOUPLED_COUPLING, DrivePair
from ddarm_tools.design.errors import DesignInputError, SingularConfigurationError

L1, L4, KM = 0.40, 0.65, 2.366   # prototype I, YT §2.3.3 (closed-form reference only)


def test_l_is_symmetric_positive_definite_away_from_singularities():
    arm = load_arm("kd_type1")
    rng = np.random.default_rng(11)
    for q in rng.uniform(-np.pi, np.pi, (50, 2)):
        if abs(np.sin(q[1])) < 0.05:      # within ~3° of the straight/folded singularity
            continue
        lmat = pw.dissipation_matrix(arm.tip_jacobian_planar(q), (2.0, 1.5))
        np.testing.assert_allclose(lmat, lmat.T, rtol=0, atol=1e-15)
        assert np.all(np.linalg.eigvalsh(lmat) > 0)


def test_five_bar_l_matches_the_thesis_elements():
    drives = DrivePair(load_arm("prototype1_fivebar"))
    t1, t2 = 0.3, 1.4
    lmat = pw.dissipation_matrix(drives.jacobians(drives.q_from_angles(t1, t2 - t1))[0], drives.km)
    s1, c1, s2, c2 = np.sin(t1), np.cos(t1), np.sin(t2), np.cos(t2)
    ref = np.array([[L1**2 * s1**2 + L4**2 * s2**2, -(L1**2 * s1 * c1 + L4**2 * s2 * c2)],
                    [-(L1**2 * s1 * c1 + L4**2 * s2 * c2), L1**2 * c1**2 + L4**2 * c2**2]]) / KM**2
    np.testing.assert_allclose(lmat, ref, rtol=1e-12)


@pytest.mark.parametrize("elbow_deg", [20.0, 35.0, 60.0, 90.0, 170.0])
def test_lambda_m_of_both_drives_equals_2_7_and_2_8(elbow_deg):
    parallel, serial = DrivePair(load_arm("prototype1_fivebar")).lambda_m(np.radians(elbow_deg))
    assert parallel == pytest.approx(0.5 * (L1**2 + L4**2) / KM**2, rel=1e-12)
    ref = 0.5 * (L1**2 + 2 * L4**2) / KM**2 - L1 * L4 / KM**2 * np.cos(np.radians(elbow_deg))
    assert serial == pytest.approx(ref, rel=1e-12)


def test_crossover_and_weakest_force():
    drives = DrivePair(load_arm("prototype1_fivebar"))
    assert drives.crossover() == pytest.approx(np.arccos(L4 / (2 * L1)), abs=1e-9)
    force, where = drives.weakest_force(1000.0, 0)
    # lambda_min <= l1²/km² everywhere, equal with the input links orthogonal
    assert force == pytest.approx(np.sqrt(1000.0 * KM**2 / L1**2), rel=1e-6)
    assert where == pytest.approx(np.pi / 2, abs=1e-4)
    # seed comparison: "estimated 190 N" (YT §2.3.3) is printed to 2 figures
    assert abs(force - 190.0) <= 10.0
    assert pw.crossover_elbow_angle(0.3, 0.7) is None


def test_force_ellipse_rejects_singular_and_bad_power():
    jac = np.array([[1.0, 2.0], [0.5, 1.0]])
    with pytest.raises(SingularConfigurationError):
        pw.force_ellipse(pw.dissipation_matrix(jac, 2.0), 1000.0)
    with pytest.raises(DesignInputError, match="dissipation"):
        pw.force_ellipse(np.eye(2), -1.0)
    with pytest.raises(DesignInputError, match="motor constants"):
        pw.dissipation_matrix(np.eye(2), (2.0, 0.0))


def test_decoupling_residuals_vanish_for_mit_3dof_and_not_for_unbalanced():
    balanced = dec.survey_inertia(load_arm("mit_3dof"), 5)
    unbalanced = dec.survey_inertia(load_arm("mit_3dof_unbalanced"), 5)
    assert balanced.max_coupling < DECOUPLED_COUPLING
    assert unbalanced.max_coupling > 1e-3
    # h22, h33 constant for the decoupled arm (rounding level), h11 not (it depends on a2, a3)
    assert np.all(balanced.diagonal_variation[1:] < 1e-12) and balanced.diagonal_variation[0] > 0.1


def test_redistribution_decouples_the_unbalanced_set():
    params = load_arm("mit_3dof_unbalanced").params
    fixed, changes = dec.thesis_redistribution(params)
    assert changes
    res = decoupling_residuals(fixed)
    # kg m² coefficients of terms of order 0.1-1 kg m²: rounding only
    assert max(abs(v) for v in (res.c12, res.c13, res.c23)) < 1e-12
    assert dec.survey_inertia(ArmModel.from_params(fixed), 5).max_coupling < DECOUPLED_COUPLING
    assert fixed.linkage_mass_kg == pytest.approx(params.linkage_mass_kg, rel=1e-12)


def test_grid_and_redistribution_bad_input():
    with pytest.raises(DesignInputError, match="grid"):
        dec.survey_inertia(load_arm("mit_3dof"), 1)
    with pytest.raises(DesignInputError, match="parallel_drive"):
        dec.thesis_redistribution(load_arm("kd_type1").params)
