"""The scenario builders and the browser viewer from a script (experiments_py.cpp's
build_scenario, viewer_py.cpp): a scenario's diagram put into a diagram of one's own with the
viewer attached from outside records the run at 30 Hz with the robot, the tool and the clearance;
the replay page decodes to those frames; a scene without the viewer's outputs is refused naming
the missing one."""

import pytest

import dac


def test_a_scenario_in_ones_own_diagram_with_the_viewer_attached(tmp_path):
    scenario = dac.build_scenario("planar_unknown", {"run": {"duration": 0.3}})
    assert scenario["threshold"] > 0 and scenario["model"].num_joints() == 3
    builder = dac.DiagramBuilder()
    experiment = builder.AddSystem(scenario["diagram"])
    viewer = dac.Viewer(scenario["config"]["arm"]["urdf"], publish_period=0.1,
                        surface_normal=scenario["surface_normal"])
    assert viewer.url() == ""  # no live server without a port
    viewer.Attach(builder, experiment, scenario["model"])
    diagram = builder.Build("with_viewer")
    simulator = dac.Simulator(diagram)
    simulator.AdvanceTo(0.3)
    page = viewer.Finish(str(tmp_path), "planar", "planar unknown from Python")
    assert viewer.num_frames() == 4  # t = 0, 0.1, 0.2, 0.3
    html = (tmp_path / "planar.html").read_text()
    assert page.endswith("planar.html") and "planar unknown from Python" in html


def test_a_scene_without_the_viewers_outputs_is_refused_naming_the_output():
    builder = dac.DiagramBuilder()
    source = builder.AddSystem(dac.ConstantVectorSource([1.0, 2.0, 3.0]))
    viewer = dac.Viewer()
    model = dac.RobotModel.FromUrdf("package://dac/models/planar3.urdf")
    with pytest.raises(ValueError, match="no output 'robot_state'"):
        viewer.Attach(builder, source, model)


def test_an_unknown_scenario_is_named():
    with pytest.raises(ValueError, match="unknown scenario 'planar'"):
        dac.build_scenario("planar")
