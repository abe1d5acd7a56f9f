"""The constraint blocks from Python (constraints_py.cpp): clouds from numpy arrays and files, the
metaball field's value, gradient and Hessian at numpy points (hypothesis properties against
finite differences), the blocks in a diagram, bad input named."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import dac

R = 0.02
OPTIONS = dac.ImplicitFieldOptions(radius=R, r_min=0.01)


def random_cloud(seed, n=40):
    rng = np.random.default_rng(seed)
    return rng.uniform(-0.03, 0.03, size=(n, 3))


finite = st.floats(min_value=-1.0, max_value=1.0, allow_nan=False)


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), offset=st.tuples(finite, finite, finite))
def test_gradient_and_hessian_match_finite_differences(seed, offset):
    points = random_cloud(seed)
    field = dac.ImplicitField(dac.PointCloud(points), OPTIONS)
    x = points[seed % len(points)] + 0.01 * np.array(offset)  # within reach of the cloud
    h = 1e-6
    steps = np.vstack([x + h * e for e in np.eye(3)] + [x - h * e for e in np.eye(3)] + [x])
    f, g, H = field.Evaluate(steps)
    grad_fd = (f[:3] - f[3:6]) / (2 * h)
    hess_fd = (g[:3] - g[3:6]) / (2 * h)  # row k: d(grad)/dx_k
    scale = max(1.0, np.abs(g[6]).max())
    np.testing.assert_allclose(g[6], grad_fd, rtol=1e-5, atol=1e-6 * scale)
    hscale = max(1.0, np.abs(H[6]).max())
    np.testing.assert_allclose(H[6], hess_fd, rtol=1e-4, atol=1e-5 * hscale)
    np.testing.assert_allclose(H[6], H[6].T, rtol=1e-14, atol=1e-14 * hscale)


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2**32 - 1))
def test_threshold_out_of_reach_forbidden_at_the_points(seed):
    points = random_cloud(seed)
    field = dac.ImplicitField(dac.PointCloud(points), OPTIONS)
    far = np.array([[1.0, 1.0, 1.0], [-0.2, 0.0, 0.0]])
    f, g, H = field.Evaluate(far)
    np.testing.assert_array_equal(f, field.threshold())  # f = T - sum psi, eq. (2)
    np.testing.assert_array_equal(g, 0.0)
    np.testing.assert_array_equal(H, 0.0)
    f, _, _ = field.Evaluate(points[:5])
    assert all(fi == field.Value(p) for fi, p in zip(f, points[:5]))
    assert np.all(f <= 0)  # within r_min of a point: the forbidden region


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2**32 - 1))
def test_values_on_a_grid_are_the_fields_values_at_its_nodes(seed):
    points = random_cloud(seed)
    field = dac.ImplicitField(dac.PointCloud(points), OPTIONS)
    rng = np.random.default_rng(seed)
    lo, hi = points.min(axis=0) - 0.01, points.max(axis=0) + 0.01
    xs, ys, zs = (np.sort(rng.uniform(lo[a], hi[a], size=int(rng.integers(1, 7)))) for a in range(3))
    f = field.ValuesOnGrid(xs, ys, zs)
    assert f.shape == (len(zs), len(ys), len(xs))
    for k, z in enumerate(zs):
        for j, y in enumerate(ys):
            for i, x in enumerate(xs):
                assert abs(f[k, j, i] - field.Value(np.array([x, y, z]))) <= 1e-12 * field.threshold()
    with pytest.raises(ValueError, match=r"ys decreases at \[1\]"):
        field.ValuesOnGrid(xs, [1.0, 0.0], zs)


@settings(max_examples=40, deadline=None)
@given(points=st.lists(st.tuples(finite, finite, finite), min_size=1, max_size=50))
def test_xyz_file_round_trip(points, tmp_path_factory):
    cloud = dac.PointCloud(np.array(points))
    path = str(tmp_path_factory.mktemp("xyz") / "cloud.xyz")
    dac.SaveXyz(cloud, path)
    np.testing.assert_array_equal(dac.LoadPointCloud(path).positions(), np.array(points))


def test_bad_input_is_named(tmp_path):
    with pytest.raises(ValueError, match=r"N×3 array of points, got shape \(3,\)"):
        dac.PointCloud(np.zeros(3))
    field = dac.ImplicitField(dac.PointCloud(random_cloud(1)), OPTIONS)
    with pytest.raises(ValueError, match="point 1 is not finite"):
        field.Evaluate(np.array([[0.0, 0.0, 0.0], [np.nan, 0.0, 0.0]]))
    with pytest.raises(ValueError, match="non-finite"):
        dac.PointCloud(np.array([[0.0, np.inf, 0.0]]))
    assert len(dac.PointCloud(np.array([[0.0, np.inf, 0.0], [1, 2, 3]]),
                              dac.NonFinitePolicy.kDropAndCount)) == 1
    missing = str(tmp_path / "missing.xyz")
    with pytest.raises(RuntimeError, match="missing.xyz"):
        dac.LoadPointCloud(missing)


def test_blocks_in_a_diagram():
    points = random_cloud(7)
    b = dac.DiagramBuilder()
    source = b.AddNamedSystem("surface", dac.PointCloudSource(dac.PointCloud(points)))
    field = b.AddNamedSystem("field", dac.MetaballField(OPTIONS))
    sensor = b.AddNamedSystem("clearance", dac.ClearanceSensor())
    b.Connect(source.get_cloud_output_port(), field.get_cloud_input_port())
    b.Connect(field.get_field_output_port(), sensor.get_true_field_input_port())
    tool = points[0] + np.array([0.0, 0.0, 0.005])
    b.FixInput(sensor.get_tool_position_input_port(), tool)
    b.ExportOutput(sensor.get_clearance_output_port(), "clearance")
    diagram = b.Build("clearance_check")
    context = diagram.CreateDefaultContext()
    clearance = diagram.get_output_port(0).Eval(context)
    expected = np.min(np.linalg.norm(points - tool, axis=1))
    assert clearance[0] == pytest.approx(expected, rel=1e-12)
    field_value = field.get_field_output_port().Eval(diagram.GetSubsystemContext(field, context))
    assert isinstance(field_value, dac.ImplicitField)
    assert field_value.Evaluate(tool[None, :])[0][0] == field_value.Value(tool)
    cloud = source.get_cloud_output_port().Eval(diagram.GetSubsystemContext(source, context))
    np.testing.assert_array_equal(cloud.positions(), points)


def test_the_moving_surface_blocks_read_their_config_sections():
    phantom = dac.PhantomDynamics({"spacing": 0.01, "half_width": 0.02, "half_length": 0.02,
                                   "rim_fraction": 1.0})  # the whole patch moves as one
    rest = phantom.rest_positions()
    assert rest.shape == (phantom.num_points(), 3) and phantom.num_points() == 25
    assert phantom.marker_rest_positions().shape == (2, 3)
    b = dac.DiagramBuilder()
    source = b.AddNamedSystem("actuator", dac.ConstantVectorSource(np.array([0.003])))
    phantom = b.AddNamedSystem("phantom", phantom)
    surface = b.AddNamedSystem("surface", dac.MarkerTemplateSource(
        dac.PointCloud(rest), phantom.marker_rest_positions(), {"hold_period": 0.0}))
    sensor = b.AddNamedSystem("sensor", dac.SampledCloudSensor({"rate": 40.0}))
    b.Connect(source.get_output_port(), phantom.get_actuator_input_port())
    b.Connect(phantom.get_markers_output_port(), surface.get_markers_input_port())
    b.Connect(surface.get_cloud_output_port(), sensor.get_cloud_input_port())
    b.ExportOutput(sensor.get_cloud_output_port(), "sensed")
    simulator = dac.Simulator(b.Build("moving_surface"))
    simulator.AdvanceTo(0.5)  # the patch settles 3 mm up (ωn = 10π rad/s, ζ = 0.7)
    sensed = simulator.get_system().get_output_port(0).Eval(simulator.get_context())
    np.testing.assert_allclose(sensed.positions() - rest, [[0.0, 0.0, 0.003]] * 25, atol=2e-5)
    with pytest.raises(ValueError, match="PhantomDynamics options: 'spacing': must be > 0"):
        dac.PhantomDynamics({"spacing": -1})
    with pytest.raises(ValueError, match="'colour': unknown key"):
        dac.PhantomDynamics({"colour": 1})
    with pytest.raises(ValueError, match="SampledCloudSensor options: 'rate'"):
        dac.SampledCloudSensor({"rate": 0})
    with pytest.raises(ValueError, match="reference_markers: expected an N×3 array"):
        dac.MarkerTemplateSource(dac.PointCloud(rest), np.zeros((2, 2)))
    with pytest.raises(ValueError, match="MarkerTemplateSource options: 'hold_period'"):
        dac.MarkerTemplateSource(dac.PointCloud(rest), np.zeros((2, 3)), {"hold_period": -1})
    with pytest.raises(ValueError, match="MetaballField options: 'r_min'"):
        dac.MetaballField({"radius": 0.01, "r_min": 0.02})
