"""The primitives from Python (primitives_py.cpp): a diagram built in Python gives the same log,
bit for bit, as the same diagram built in C++ (python_twin.cpp), under each integrator; the
logger's samples come back as numpy arrays."""

import numpy as np
import pytest

import dac


def config_named(name):
    config = dac.SimulatorConfig()
    config.progress_bar = False
    if name == "bdf":
        config.integrator = dac.IntegratorScheme.kCvodeBdf
    elif name == "adams":
        config.integrator = dac.IntegratorScheme.kCvodeAdams
    else:
        config.integrator = dac.IntegratorScheme.kArkodeExplicitRk
        config.explicit_rk_order = 3
    return config


def build_primitives():
    """python_twin.cpp's Primitives(), block for block."""
    b = dac.DiagramBuilder()
    sine = b.AddNamedSystem("sine", dac.Sine(1.5, 2.0, 0.3, 2))
    gain = b.AddNamedSystem("gain", dac.Gain(np.array([[1.0, -0.5], [0.25, 2.0]])))
    bias = b.AddNamedSystem("bias", dac.ConstantVectorSource(np.array([0.1, -0.2])))
    adder = b.AddNamedSystem("adder", dac.Adder(2, 2))
    integrator = b.AddNamedSystem("integrator", dac.Integrator(np.array([1.0, 0.0])))
    hold = b.AddNamedSystem("hold", dac.ZeroOrderHold(0.01, 2))
    logger_x = b.AddNamedSystem("logger_x", dac.VectorLogger(2, 0.005))
    logger_h = b.AddNamedSystem("logger_h", dac.VectorLogger(2))
    b.Connect(sine.get_value_output_port(), gain.get_input_port())
    b.Connect(gain.get_output_port(), adder.get_input_port(0))
    b.Connect(bias.get_output_port(), adder.get_input_port(1))
    b.Connect(adder.get_output_port(), integrator.get_input_port())
    b.Connect(integrator.get_output_port(), hold.get_input_port())
    b.Connect(integrator.get_output_port(), logger_x.get_input_port())
    b.Connect(hold.get_output_port(), logger_h.get_input_port())
    return b.Build("primitives"), logger_x, logger_h


@pytest.mark.parametrize("integrator", ["bdf", "adams", "rk"])
def test_same_log_bit_for_bit_as_cpp(integrator, twin, tmp_path):
    diagram, logger_x, logger_h = build_primitives()
    simulator = dac.Simulator(diagram, None, config_named(integrator))
    simulator.AdvanceTo(2.0)
    root = simulator.get_context()
    py_prefix = str(tmp_path / "py")
    logger_x.WriteCsv(logger_x.GetMyContextFromRoot(root), py_prefix + "_x.csv")
    logger_h.WriteCsv(logger_h.GetMyContextFromRoot(root), py_prefix + "_h.csv")
    cpp_prefix = twin("primitives", integrator, 2.0)
    for suffix in ("_x.csv", "_h.csv"):
        with open(py_prefix + suffix, "rb") as py, open(cpp_prefix + suffix, "rb") as cpp:
            py_bytes, cpp_bytes = py.read(), cpp.read()
        assert py_bytes.count(b"\n") > 100
        assert py_bytes == cpp_bytes, suffix

    # The same samples as numpy arrays, exactly (the CSV's decimals round-trip).
    log = logger_x.GetLog(logger_x.GetMyContextFromRoot(root))
    times, data = log.sample_times(), log.data()
    assert data.shape == (2, log.num_samples()) and times.shape == (log.num_samples(),)
    cpp = np.loadtxt(cpp_prefix + "_x.csv", delimiter=",", skiprows=1)
    np.testing.assert_array_equal(times, cpp[:, 0])
    np.testing.assert_array_equal(data.T, cpp[:, 1:])


def test_log_arrays_are_owned_copies():
    diagram, logger_x, _ = build_primitives()
    simulator = dac.Simulator(diagram, None, config_named("bdf"))
    simulator.AdvanceTo(0.1)
    log = logger_x.GetLog(logger_x.GetMyContextFromRoot(simulator.get_context()))
    data = log.data()
    first = data.copy()
    simulator.AdvanceTo(0.5)  # the log grows (and may move): the array stays valid and unchanged
    np.testing.assert_array_equal(data, first)
    assert log.num_samples() > first.shape[1]
    assert data.flags["F_CONTIGUOUS"] and data.flags["OWNDATA"]


def test_sine_and_trajectory_ports():
    sine = dac.Sine(2.0, 1.0, 0.0, 1)
    context = sine.CreateDefaultContext()
    context.SetTime(0.5)
    assert sine.get_value_output_port().Eval(context)[0] == pytest.approx(2.0 * np.sin(0.5))
    with pytest.raises(IndexError, match="3 output ports"):
        sine.get_output_port()
    traj = dac.TrajectorySource([0.0, 1.0], np.array([[0.0, 2.0]]),
                                dac.TrajectoryInterpolation.kPiecewiseLinear)
    assert traj.value(0.25)[0] == pytest.approx(0.5)


def test_take_log_hands_the_samples_over_without_a_copy():
    import gc

    b = dac.DiagramBuilder()
    sine = b.AddNamedSystem("sine", dac.Sine(1.0, 6.0, 0.0, 1))
    logger = b.AddNamedSystem("logger", dac.VectorLogger(1, 0.01))
    b.Connect(sine.get_value_output_port(), logger.get_input_port())
    simulator = dac.Simulator(b.Build("take"))
    simulator.AdvanceTo(1.0)
    context = logger.GetMyContextFromRoot(simulator.get_context())
    copied = logger.GetLog(context).data()
    times, data = logger.TakeLog(context)
    assert data.shape == (1, 101) and times.shape == (101,) and data.flags.f_contiguous
    assert not data.flags.owndata and not times.flags.owndata  # the moved C++ buffers
    np.testing.assert_array_equal(data, copied)
    np.testing.assert_allclose(data[0], np.sin(6.0 * times), rtol=0, atol=1e-15)
    assert logger.GetLog(context).num_samples() == 0
    simulator.AdvanceTo(1.05)  # logging goes on into the emptied log; the arrays keep theirs
    assert logger.GetLog(context).num_samples() == 5 and data.shape == (1, 101)
    del simulator, context, logger, sine, b
    gc.collect()
    np.testing.assert_array_equal(data, copied)  # they own their samples
