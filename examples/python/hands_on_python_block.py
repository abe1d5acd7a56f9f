#!/usr/bin/env python3
"""A block written in Python in the hands-on loop: the README's diagram (the LWR plant, a
surface, the metaball field, the HandsOnController, a 1 kHz torque hold) built in Python, with
the operator's hand a dac.LeafSystem that pushes the tool down onto the surface for a while; the
controller switches to its constrained mode when the level set at the tool falls to f_engage.

    PYTHONPATH=build/release/python /usr/bin/python3 examples/python/hands_on_python_block.py
"""

import argparse

import numpy as np

import dac


class OperatorHand(dac.LeafSystem):
    """A push of `force` newtons down (−z) between t_on and t_off (output: the tool force)."""

    def __init__(self, force, t_on, t_off):
        super().__init__()
        self.force, self.t_on, self.t_off = force, t_on, t_off
        self.DeclareVectorOutputPort("force", 3, self.calc, depends_on="t")

    def calc(self, context, out):
        t = context.get_time()
        out[:] = [0.0, 0.0, -self.force if self.t_on <= t < self.t_off else 0.0]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=0.6)
    parser.add_argument("--force", type=float, default=3.0)
    args = parser.parse_args()

    model = dac.RobotModel.FromUrdf("package://dac/models/lwr4plus.urdf")
    b = dac.DiagramBuilder()
    robot = b.AddNamedSystem("robot", dac.MultibodyPlant(
        model, initial_positions=np.array([0.0, 0.5, 0.0, -1.2, 0.0, 0.8, 0.0])))
    # A flat patch 3 cm below the tool's start (-0.625, 0, 0.548).
    points = np.array([[-0.625 + 0.005 * i, 0.005 * j, 0.518] for i in range(-20, 21)
                       for j in range(-20, 21)])
    surface = b.AddNamedSystem("surface", dac.PointCloudSource(dac.PointCloud(points)))
    field = b.AddNamedSystem("field", dac.MetaballField(dac.ImplicitFieldOptions(0.02, 0.01)))
    options = dac.HandsOnControllerOptions()
    options.engage_level, options.disengage_level = 0.08, 0.16  # the flagship's levels
    options.implicit_function_kp, options.implicit_function_kd = 5000.0, 141.0  # and gains
    controller = b.AddNamedSystem("controller", dac.HandsOnController(7, options))
    hold = b.AddNamedSystem("torque_hold", dac.ZeroOrderHold(1e-3, 7))
    hand = b.AddNamedSystem("hand", OperatorHand(args.force, 0.1, 0.5))
    tool = b.AddNamedSystem("tool_log", dac.VectorLogger(3, 1e-3))
    level = b.AddNamedSystem("level_log", dac.VectorLogger(1, 1e-3))
    b.Connect(surface.get_cloud_output_port(), field.get_cloud_input_port())
    b.Connect(robot.get_dynamics_output_port(), controller.get_dynamics_input_port())
    b.Connect(robot.get_robot_state_output_port(), controller.get_robot_state_input_port())
    b.Connect(field.get_field_output_port(), controller.get_field_input_port())
    b.Connect(controller.get_torque_output_port(), hold.get_input_port())
    b.Connect(hold.get_output_port(), robot.get_torque_input_port())
    b.Connect(hand.get_output_port(), robot.get_tool_force_input_port())
    b.Connect(robot.get_tool_position_output_port(), tool.get_input_port())
    b.Connect(controller.get_level_set_output_port(), level.get_input_port())
    diagram = b.Build("hands_on")

    simulator = dac.Simulator(diagram, None, dac.NonStiffConfig())
    simulator.AdvanceTo(args.duration)
    root = simulator.get_context()
    x = tool.GetLog(tool.GetMyContextFromRoot(root)).data()
    f = level.GetLog(level.GetMyContextFromRoot(root)).data()[0]
    moved = np.linalg.norm(x[:, -1] - x[:, 0])
    print(f"tool moved {1e3 * moved:.2f} mm, lowest z {x[2].min():.4f} m; level set from "
          f"{f[0]:.4f} to {f[-1]:.4f} (min {f.min():.4f}); {simulator.get_statistics().ToString()}")
    assert np.all(np.isfinite(x)) and moved > 0


if __name__ == "__main__":
    main()
