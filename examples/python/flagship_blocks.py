#!/usr/bin/env python3
"""The flagship (the LWR phantom experiment, paper §IV.B) assembled block by block in Python: the
same blocks, wiring and order as the C++ builder (diagrams/lwr_phantom.cpp, BuildLwrPhantom),
each block's options the section of the scenario's config dict, then wrapped with the run's
recorder and simulated as run_experiment simulates it. Its log equals the C++ builder's, bit for
bit (tests/diagrams/python/test_flagship_blocks_py.py).

    PYTHONPATH=build/release/python /usr/bin/python3 examples/python/flagship_blocks.py \\
        --duration 2 --out out/python

Edit a block here (a gain, another field, a block of your own) and run it again.
"""

import argparse
import math
import os

import numpy as np

import dac


def scenario_config(overrides=None):
    """The scenario's default config (every key) with `overrides` merged into its sections."""
    config = dac.default_config("lwr_phantom")
    for key, value in (overrides or {}).items():
        if isinstance(value, dict):
            config[key].update(value)
        else:
            config[key] = value
    return config


def build_flagship(config):
    """The LWR phantom diagram from `config` (a full lwr_phantom config dict); returns the diagram
    and the facts the run needs: the robot's joint count and the true surface's normal."""
    arm, plant = config["arm"], config["plant"]
    compensated = not config["predicted"] and dac.compensation_enabled(
        config["compensation"], config["sensor"]["latency"])
    if compensated and config["sensor"]["point_dropout"] > 0:
        raise ValueError("flagship_blocks: 'compensation.model' needs the sensor's points to "
                         "correspond to the template's ('sensor.point_dropout' = 0); set "
                         "'compensation.model: off'")
    model = dac.load_arm(arm)  # the controller's model
    n = model.num_joints()
    b = dac.DiagramBuilder()
    q0 = np.array(arm["initial_positions"], dtype=float)
    robot = b.AddNamedSystem(
        "robot", dac.make_plant_robot(plant, dac.load_plant_model(arm, plant, model), q0))

    # The phantom and its true surface: the same dynamics and actuator, finer points.
    a = config["actuator"]
    actuator = b.AddNamedSystem(
        "actuator", dac.Sine(a["amplitude"], 2.0 * math.pi * a["frequency_hz"], a["phase"], 1,
                             a["bias"]))
    phantom = b.AddNamedSystem("phantom", dac.PhantomDynamics(config["phantom"]))
    b.Connect(actuator.get_value_output_port(), phantom.get_actuator_input_port())
    true_surface = b.AddNamedSystem(
        "true_surface", dac.PhantomDynamics(dict(config["phantom"],
                                                 spacing=config["truth_spacing"])))
    b.Connect(actuator.get_value_output_port(), true_surface.get_actuator_input_port())
    true_field = b.AddNamedSystem("true_field", dac.MetaballField(config["field"]))
    b.Connect(true_surface.get_cloud_output_port(), true_field.get_cloud_input_port())

    # What the controller sees: the phantom's points (predicted, eq. 15), or its markers through
    # the template and the 40 Hz tracker (unpredicted, eq. 17), the tracker's latency
    # compensated when on (the surface predicted to now, with a margin on the threshold).
    if config["predicted"]:
        cloud = phantom.get_cloud_output_port()
    else:
        rest = dac.PointCloud(phantom.rest_positions())
        surface = b.AddNamedSystem("surface", dac.MarkerTemplateSource(
            rest, phantom.marker_rest_positions(), config["markers"]))
        b.Connect(phantom.get_markers_output_port(), surface.get_markers_input_port())
        sensor = b.AddNamedSystem("sensor", dac.SampledCloudSensor(config["sensor"]))
        b.Connect(surface.get_cloud_output_port(), sensor.get_cloud_input_port())
        cloud = sensor.get_cloud_output_port()
    if compensated:  # the sensor's points are the template's, moved: its own reference
        field_output = dac.add_compensated_field(
            b, cloud, rest, rest.positions(), config["field"], config["compensation"],
            phantom.RestPoint(0.0, 0.0), phantom.normal(), config["controller"]["f_disengage"])
    else:
        field = b.AddNamedSystem("field", dac.MetaballField(config["field"]))
        b.Connect(cloud, field.get_cloud_input_port())
        field_output = field.get_field_output_port()

    # The hands-on controller (eq. 20 / 21), its torque held for the controller period.
    feed_forward = config["predicted"] or (compensated and config["compensation"]["feed_forward"])
    controller = b.AddNamedSystem(
        "controller", dac.HandsOnController(n, config["controller"],
                                            use_feed_forward=feed_forward))
    b.Connect(dac.add_controller_dynamics(b, plant, model, robot),
              controller.get_dynamics_input_port())
    b.Connect(robot.get_robot_state_output_port(), controller.get_robot_state_input_port())
    b.Connect(field_output, controller.get_field_input_port())
    torque = dac.add_plant_torque_path(b, plant, controller.get_torque_output_port(),
                                       config["controller_period"], robot)

    # The operator's hand: its path's value and derivatives drive the spring on the tool.
    hand_config = config["hand"]
    waypoints = np.array(hand_config["waypoints"], dtype=float)
    hand_path = b.AddNamedSystem("hand_path", dac.TrajectorySource(
        list(waypoints[:, 0]), waypoints[:, 1:].T.copy(),
        dac.TrajectoryInterpolation.kCubicClamped if hand_config["cubic"]
        else dac.TrajectoryInterpolation.kPiecewiseLinear))
    hand_target = b.AddNamedSystem("hand_target", dac.Multiplexer([3, 3, 3]))
    b.Connect(hand_path.get_value_output_port(), hand_target.get_input_port(0))
    b.Connect(hand_path.get_first_derivative_output_port(), hand_target.get_input_port(1))
    b.Connect(hand_path.get_second_derivative_output_port(), hand_target.get_input_port(2))
    hand = b.AddNamedSystem("hand", dac.OperatorHand(
        {k: hand_config[k] for k in ("stiffness", "damping", "max_force")}, 9))
    b.Connect(robot.get_dynamics_output_port(), hand.get_dynamics_input_port())
    b.Connect(hand_target.get_output_port(), hand.get_hand_target_input_port())
    b.Connect(hand.get_force_output_port(), robot.get_tool_force_input_port())

    # The experiment's outputs (diagrams/experiment_diagram.h), in the builder's order.
    b.ExportOutput(robot.get_tool_position_output_port(), "tool_position")
    b.ExportOutput(hand_path.get_value_output_port(), "target_position")
    b.ExportOutput(hand.get_force_output_port(), "user_force")
    b.ExportOutput(controller.get_mode_output_port(), "engaged")
    b.ExportOutput(controller.get_level_set_output_port(), "level_set")
    b.ExportOutput(controller.get_last_switch_output_port(), "last_switch")
    b.ExportOutput(torque, "torque")
    b.ExportOutput(true_field.get_field_output_port(), "true_field")
    b.ExportOutput(field_output, "field")
    b.ExportOutput(robot.get_robot_state_output_port(), "robot_state")
    diagram = b.Build("lwr_phantom_predicted" if config["predicted"] else "lwr_phantom")
    return diagram, n, phantom.normal()


def run_flagship(config):
    """Builds the flagship from `config`, wraps it with the run's recorder and simulates it as
    run_experiment does (through the snapshot instants, to the run's duration); returns the
    log's columns, the log (rows × columns) and the mode switches."""
    experiment, n, normal = build_flagship(config)
    run = config["run"]
    b = dac.DiagramBuilder()
    b.AddSystem(experiment)
    recorder = b.AddNamedSystem("recorder", dac.RunRecorder(n, run["log_period"], True, normal))
    for name in ("tool_position", "target_position", "user_force", "engaged", "level_set",
                 "torque", "true_field", "robot_state", "last_switch"):
        b.Connect(experiment.GetOutputPort(name),
                  getattr(recorder, "get_" + name + "_input_port")())
    diagram = b.Build("dac_lwr_phantom")
    simulator = dac.Simulator(diagram, None, dac.run_simulator_config(run))
    simulator.Initialize()
    context = simulator.get_context()
    for t in sorted(t for t in run["snapshot_times"] if t <= run["duration"]):
        if t > context.get_time():
            simulator.AdvanceTo(t)
    if run["duration"] > context.get_time():
        simulator.AdvanceTo(run["duration"])
    return (recorder.GetLogColumns(context), recorder.GetLog(context),
            recorder.GetSwitches(context))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=2.0, help="simulated seconds")
    parser.add_argument("--kp", type=float, default=None, help="Kp of the IF task (eq. 15/17)")
    parser.add_argument("--latency", type=float, default=0.0,
                        help="tracker latency (s); > 0: compensated")
    parser.add_argument("--out", default="out/python", help="output folder")
    args = parser.parse_args()

    config = scenario_config({"run": {"duration": args.duration},
                              "sensor": {"latency": args.latency}})
    if args.kp is not None:
        config["controller"]["implicit_function"]["kp"] = args.kp
    columns, log, switches = run_flagship(config)
    os.makedirs(args.out, exist_ok=True)
    path = os.path.join(args.out, "flagship_blocks.csv")
    np.savetxt(path, log, delimiter=",", header=",".join(columns), comments="")
    level_set = log[:, columns.index("level_set")]
    print(f"rows {len(log)}  switches {len(switches)}  max f at the tool "
          f"{level_set.max():.6g}  -> {path}")


if __name__ == "__main__":
    main()
