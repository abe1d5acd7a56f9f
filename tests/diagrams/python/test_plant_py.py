"""The plant effects from Python (plant_py.cpp): the plant section as a dict of its config keys,
the torque path added to one's own diagram (hold, friction, torque noise): a seeded noise is
reproducible and another seed is not the same run; bad keys are named as the config file's."""

import numpy as np
import pytest

import dac


def posture_run(plant, duration=0.5):
    model = dac.RobotModel.FromUrdf("package://dac/models/planar3.urdf")
    b = dac.DiagramBuilder()
    robot = b.AddNamedSystem("robot", dac.make_plant_robot(plant, model, np.zeros(3)))
    q_des = b.AddNamedSystem("q_des", dac.ConstantVectorSource(np.array([0.3, -0.4, 0.2])))
    posture = b.AddNamedSystem("posture", dac.PostureTask(3, {"kp": 100.0, "kd": 20.0}))
    hierarchy = b.AddNamedSystem("hierarchy", dac.TaskHierarchy(3, [3]))
    no_force = b.AddNamedSystem("no_force", dac.ConstantVectorSource(np.zeros(3)))
    dynamics = dac.add_controller_dynamics(b, plant, model, robot)
    b.Connect(robot.get_robot_state_output_port(), posture.get_robot_state_input_port())
    b.Connect(q_des.get_output_port(), posture.get_q_desired_input_port())
    b.Connect(dynamics, hierarchy.get_dynamics_input_port())
    b.Connect(posture.get_task_output_port(), hierarchy.get_task_input_port(0))
    dac.add_plant_torque_path(b, plant, hierarchy.get_torque_output_port(), 1e-3, robot)
    b.Connect(no_force.get_output_port(), robot.get_tool_force_input_port())
    logger = b.AddNamedSystem("logger", dac.VectorLogger(3, 1e-2))
    b.Connect(robot.get_positions_output_port(), logger.get_input_port())
    diagram = b.Build("plant_effects")
    simulator = dac.Simulator(diagram)
    simulator.AdvanceTo(duration)
    names = {diagram.get_subsystem(i).get_name() for i in range(diagram.num_subsystems())}
    return logger.GetLog(logger.GetMyContextFromRoot(simulator.get_context())).data(), names


def test_the_torque_path_holds_adds_friction_and_a_seeded_noise():
    clean, names = posture_run({})
    assert "torque_hold" in names and "torque_noise" not in names
    noisy = {"torque_noise_sigma": 0.5, "coulomb_friction": 0.2, "seed": 3}
    a, names = posture_run(noisy)
    assert {"torque_hold", "friction", "torque_noise", "plant_torque"} <= names
    b, _ = posture_run(noisy)
    c, _ = posture_run(dict(noisy, seed=4))
    np.testing.assert_array_equal(a, b)  # the same seed: the same run, bit for bit
    assert np.abs(a - c).max() > 1e-6    # another seed: another noise
    assert np.abs(a - clean).max() > 1e-6


def test_the_plant_section_has_the_config_files_keys_and_errors():
    config = dac.plant_config({"mass_percent": 10})
    assert config["mass_percent"] == 10 and config["dynamics"] == "nominal"
    with pytest.raises(ValueError, match="'mass_percent'"):
        dac.plant_config({"mass_percent": 100})
    with pytest.raises(ValueError, match="'nominal', 'simbody'"):
        dac.plant_config({"dynamics": "ode"})
    nominal = dac.RobotModel.FromUrdf("package://dac/models/planar3.urdf")
    heavier = dac.load_plant_model({"urdf": "package://dac/models/planar3.urdf"},
                                   {"mass_percent": 10}, nominal)
    assert heavier.num_joints() == 3
