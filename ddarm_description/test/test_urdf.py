"""The generated URDF in PyBullet: it loads, and its mass properties are the parameter set's."""
import numpy as np
import pybullet
import pytest
from description_samples import random_configurations

from ddarm_description import load_arm
from ddarm_description.urdf import generate_urdf, parse_loop_closures


@pytest.fixture
def physics():
    client = pybullet.connect(pybullet.DIRECT)
    yield client
    pybullet.disconnect(client)


def _load(arm, tmp_path, client):
    model = generate_urdf(arm)
    path = model.write(tmp_path / f"{arm.name}.urdf")
    body = pybullet.loadURDF(str(path), useFixedBase=True, flags=pybullet.URDF_USE_INERTIA_FROM_FILE,
                             physicsClientId=client)
    joints = {pybullet.getJointInfo(body, i, physicsClientId=client)[1].decode(): i
              for i in range(pybullet.getNumJoints(body, physicsClientId=client))}
    links = {pybullet.getJointInfo(body, i, physicsClientId=client)[12].decode(): i
             for i in range(pybullet.getNumJoints(body, physicsClientId=client))}
    return model, body, joints, links


def _pose(arm, model, body, joints, q, client):
    """Set actuated and passive joints consistently with the closed loop."""
    for name, value in model.joint_positions(q).items():
        pybullet.resetJointState(body, joints[name], value, physicsClientId=client)


def test_urdf_mass_properties_and_poses_match(arm, tmp_path, physics):
    model, body, joints, links = _load(arm, tmp_path, physics)
    for b in arm.bodies:
        info = pybullet.getDynamicsInfo(body, links[b.name], physicsClientId=physics)
        assert info[0] == pytest.approx(b.mass_kg, rel=1e-12)
        np.testing.assert_allclose(sorted(info[2]), sorted(np.diag(b.inertia_kg_m2)), rtol=1e-9)
    for q in random_configurations(arm, 5, seed=1):
        _pose(arm, model, body, joints, q, physics)
        for b in arm.bodies:
            com = pybullet.getLinkState(body, links[b.name], computeForwardKinematics=True, physicsClientId=physics)[0]
            np.testing.assert_allclose(com, arm.body_pose(b, q)[1], atol=1e-9)
        tip = pybullet.getLinkState(body, links["tip"], computeForwardKinematics=True, physicsClientId=physics)[4]
        np.testing.assert_allclose(tip, arm.tip_position(q), atol=1e-7)   # link frames pass through float32
        # the two halves of every cut pin coincide when the tree is posed on the closed chain
        for closure in model.loop_closures:
            points = []
            for link, xyz in ((closure.parent, closure.parent_xyz), (closure.child, closure.child_xyz)):
                state = pybullet.getLinkState(body, links[link], computeForwardKinematics=True, physicsClientId=physics)
                rot = np.array(pybullet.getMatrixFromQuaternion(state[5])).reshape(3, 3)
                points.append(np.array(state[4]) + rot @ np.array(xyz))
            np.testing.assert_allclose(points[0], points[1], atol=1e-7)
    moving = sum(pybullet.getDynamicsInfo(body, i, physicsClientId=physics)[0] for i in links.values())
    assert moving == pytest.approx(sum(b.mass_kg for b in arm.bodies) + (2e-3 if arm.params.kind == "belt_2r" else 0.0),
                                   rel=1e-9)


def test_loop_closures_round_trip(arm):
    model = generate_urdf(arm)
    assert parse_loop_closures(model.xml) == model.loop_closures
    assert len(model.loop_closures) == (0 if arm.params.kind == "serial_2r" else 1)


def test_actuated_joints_follow_the_arm(arm):
    assert generate_urdf(arm).actuated_joints == arm.joint_names


def test_mit_urdf_has_rotors_on_motor_axes():
    arm = load_arm("mit_3dof")
    rotors = {b.name: b for b in arm.bodies if b.name.endswith("_rotor")}
    assert set(rotors) == {"joint1_rotor", "joint2_rotor", "joint3_rotor"}
    assert rotors["joint2_rotor"].link == "link2" and rotors["joint3_rotor"].link == "link3"
    assert rotors["joint2_rotor"].inertia_kg_m2[1, 1] == pytest.approx(0.0256)


def test_payload_is_a_tip_mass_in_model_and_urdf(tmp_path, physics):
    plain, loaded = load_arm("mit_3dof"), load_arm("mit_3dof", payload_kg=5.0)
    q = np.radians([20.0, 70.0, -10.0])
    jt = plain.tip_jacobian(q)
    sphere = [b for b in loaded.bodies if b.name == "payload"][0].inertia_kg_m2[0, 0]
    # point mass m Jᵀ J, plus the sphere's moment on the yaw and on the forearm's pitch (joint3)
    np.testing.assert_allclose(loaded.inertia_matrix(q) - plain.inertia_matrix(q) - 5.0 * jt.T @ jt,
                               np.diag([sphere, 0.0, sphere]), atol=1e-12)
    assert loaded.gravity_torque(q)[1] > plain.gravity_torque(q)[1]
    model, body, joints, links = _load(loaded, tmp_path, physics)
    assert pybullet.getDynamicsInfo(body, links["tip"], physicsClientId=physics)[0] == pytest.approx(5.0)
    _pose(loaded, model, body, joints, q, physics)
    com = pybullet.getLinkState(body, links["tip"], computeForwardKinematics=True, physicsClientId=physics)[0]
    np.testing.assert_allclose(com, loaded.tip_position(q), atol=1e-7)


def test_negative_payload_rejected():
    with pytest.raises(ValueError, match="payload"):
        load_arm("mit_3dof", payload_kg=-1.0)
