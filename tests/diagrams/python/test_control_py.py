"""The robots and the controller from Python (multibody_py.cpp, control_py.cpp): the README's
hands-on diagram built in Python from the package's URDF and surface, simulated."""

import numpy as np
import pytest

import dac


def hands_on_diagram(hand=None, plant="MultibodyPlant"):
    model = dac.RobotModel.FromUrdf("package://dac/models/lwr4plus.urdf")
    b = dac.DiagramBuilder()
    robot = b.AddNamedSystem("robot", getattr(dac, plant)(
        model, initial_positions=np.array([0.0, 0.5, 0.0, -1.2, 0.0, 0.8, 0.0])))
    surface = b.AddNamedSystem("surface", dac.PointCloudSource(
        dac.PointCloud(np.array([[0.5 + 0.01 * i, 0.01 * j, 0.3] for i in range(-5, 6)
                                 for j in range(-5, 6)]))))
    field = b.AddNamedSystem("field", dac.MetaballField(dac.ImplicitFieldOptions(0.02, 0.01)))
    controller = b.AddNamedSystem("controller", dac.HandsOnController(7))
    hold = b.AddNamedSystem("torque_hold", dac.ZeroOrderHold(1e-3, 7))
    hand = b.AddNamedSystem("hand", hand or dac.ConstantVectorSource(np.zeros(3)))
    b.Connect(surface.get_cloud_output_port(), field.get_cloud_input_port())
    b.Connect(robot.get_dynamics_output_port(), controller.get_dynamics_input_port())
    b.Connect(robot.get_robot_state_output_port(), controller.get_robot_state_input_port())
    b.Connect(field.get_field_output_port(), controller.get_field_input_port())
    b.Connect(controller.get_torque_output_port(), hold.get_input_port())
    b.Connect(hold.get_output_port(), robot.get_torque_input_port())
    b.Connect(hand.get_output_port(), robot.get_tool_force_input_port())
    logger = b.AddNamedSystem("logger", dac.VectorLogger(7, 1e-3))
    b.Connect(robot.get_positions_output_port(), logger.get_input_port())
    return b.Build("hands_on"), robot, logger


PLANTS = ["MultibodyPlant"] + (["SimbodyPlant"] if dac.HAS_SIMBODY else [])


@pytest.mark.parametrize("plant", PLANTS)
def test_readme_diagram_from_python(plant):
    diagram, robot, logger = hands_on_diagram(plant=plant)
    assert robot.num_joints() == 7
    assert "controller" in diagram.GetGraphvizString()
    simulator = dac.Simulator(diagram, None, dac.NonStiffConfig())
    simulator.AdvanceTo(0.2)
    data = logger.GetLog(logger.GetMyContextFromRoot(simulator.get_context())).data()
    assert data.shape == (7, 201) and np.all(np.isfinite(data))
    assert data[1, 0] == 0.5


def test_a_python_hand_in_the_loop():
    class Hand(dac.LeafSystem):
        def __init__(self):
            super().__init__()
            self.DeclareVectorOutputPort("force", 3, self.calc, depends_on="t")

        def calc(self, context, out):
            out[:] = [2.0 if context.get_time() > 0.05 else 0.0, 0.0, 0.0]

    pushed, _, log_pushed = hands_on_diagram(Hand())
    free, _, log_free = hands_on_diagram()
    results = []
    for diagram, logger in ((pushed, log_pushed), (free, log_free)):
        simulator = dac.Simulator(diagram, None, dac.NonStiffConfig())
        simulator.AdvanceTo(0.2)
        results.append(logger.GetLog(logger.GetMyContextFromRoot(simulator.get_context())).data())
    assert not np.array_equal(results[0], results[1])  # the push moved the arm


def test_bad_urdf_is_named(tmp_path):
    with pytest.raises(RuntimeError, match="cannot open .*nowhere.urdf"):
        dac.RobotModel.FromUrdf(str(tmp_path / "nowhere.urdf"))
    with pytest.raises(ValueError, match="package://dac/models/none.urdf"):
        dac.RobotModel.FromUrdf("package://dac/models/none.urdf")


@pytest.mark.skipif(not dac.HAS_SIMBODY, reason="built without Simbody")
def test_both_plants_agree_over_a_short_run():
    results = []
    for plant in PLANTS:
        diagram, _, logger = hands_on_diagram(plant=plant)
        simulator = dac.Simulator(diagram, None, dac.NonStiffConfig())
        simulator.AdvanceTo(0.1)
        results.append(logger.GetLog(logger.GetMyContextFromRoot(simulator.get_context())).data())
    np.testing.assert_allclose(results[0], results[1], atol=1e-6)


def test_a_posture_controller_built_from_the_blocks_reaches_its_target():
    """PostureTask → TaskHierarchy (gravity compensated) on the planar arm: the joints settle at
    the target, which a hierarchy without the task (or with the wrong sign) would not do."""
    model = dac.RobotModel.FromUrdf("package://dac/models/planar3.urdf")
    b = dac.DiagramBuilder()
    robot = b.AddNamedSystem("robot", dac.MultibodyPlant(model, initial_positions=np.zeros(3)))
    target = np.array([0.3, -0.4, 0.2])
    q_des = b.AddNamedSystem("q_des", dac.ConstantVectorSource(target))
    posture = b.AddNamedSystem("posture", dac.PostureTask(3, {"kp": 100.0, "kd": 20.0}))
    hierarchy = b.AddNamedSystem("hierarchy", dac.TaskHierarchy(3, [3], {"factorization": "eigen"}))
    hold = b.AddNamedSystem("hold", dac.ZeroOrderHold(1e-3, 3))
    no_force = b.AddNamedSystem("no_force", dac.ConstantVectorSource(np.zeros(3)))
    b.Connect(robot.get_robot_state_output_port(), posture.get_robot_state_input_port())
    b.Connect(q_des.get_output_port(), posture.get_q_desired_input_port())
    b.Connect(robot.get_dynamics_output_port(), hierarchy.get_dynamics_input_port())
    b.Connect(posture.get_task_output_port(), hierarchy.get_task_input_port(0))
    b.Connect(hierarchy.get_torque_output_port(), hold.get_input_port())
    b.Connect(hold.get_output_port(), robot.get_torque_input_port())
    b.Connect(no_force.get_output_port(), robot.get_tool_force_input_port())
    logger = b.AddNamedSystem("logger", dac.VectorLogger(3, 1e-2))
    b.Connect(robot.get_positions_output_port(), logger.get_input_port())
    diagram = b.Build("posture")
    simulator = dac.Simulator(diagram)
    simulator.AdvanceTo(2.0)
    q = logger.GetLog(logger.GetMyContextFromRoot(simulator.get_context())).data()[:, -1]
    np.testing.assert_allclose(q, target, atol=1e-3)


def test_block_parameters_are_read_as_a_config_section():
    with pytest.raises(ValueError, match=r"PostureTask parameters: 'kp'.*>= 0, got -1"):
        dac.PostureTask(3, {"kp": -1.0})
    with pytest.raises(ValueError, match="kq"):
        dac.ImplicitFunctionTask(3, {"kq": 1.0})
    with pytest.raises(ValueError, match="'eigen', 'null_space_basis'|null_space_basis"):
        dac.TaskHierarchy(3, [1], {"factorization": "svd"})
    options = dac.task_hierarchy_options({"factorization": "eigen"})
    assert options["factorization"] == "eigen" and options["compensate_gravity"] is True
    with pytest.raises(TypeError, match="expected a dict"):
        dac.OperatorHand([1.0, 2.0])


def test_the_hands_on_controller_reads_its_config_section():
    controller = dac.HandsOnController(
        7, dac.default_config("lwr_phantom")["controller"], use_feed_forward=False)
    assert controller.get_last_switch_output_port().size() == 3
    with pytest.raises(ValueError, match="HandsOnController options: 'f_disengage': must be "
                                         "greater than f_engage"):
        dac.HandsOnController(7, {"f_engage": 0.2, "f_disengage": 0.1}, use_feed_forward=False)
    with pytest.raises(ValueError, match="'implicit_function.kq': unknown key"):
        dac.HandsOnController(7, {"implicit_function": {"kq": 1}}, use_feed_forward=False)
