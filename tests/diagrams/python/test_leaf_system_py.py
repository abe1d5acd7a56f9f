"""Blocks written in Python (leaf_system_py.cpp): a LeafSystem subclass with vector ports,
continuous state and periodic events, inside a diagram of C++ blocks and under the Simulator,
gives the same trajectory as its C++ twin (python_twin.cpp's Oscillator), bit for bit."""

import numpy as np
import pytest

import dac


class Oscillator(dac.LeafSystem):
    """x = [q, v]: q' = v, v' = -k q - c v + u; y = q; s += q every 10 ms (python_twin.cpp)."""

    def __init__(self, k, c):
        super().__init__()
        self.k, self.c = k, c
        self.DeclareVectorInputPort("u", 1)
        self.DeclareContinuousState(np.array([1.0, 0.0]))
        self.DeclareDiscreteState(np.zeros(1))
        self.DeclareVectorOutputPort("y", 1, self.calc_y, depends_on="x")
        self.DeclareVectorOutputPort("s", 1, self.calc_s, depends_on="d")
        self.DeclarePeriodicDiscreteUpdateEvent(0.01, 0.0, self.update)

    def DoCalcTimeDerivatives(self, context, derivatives):
        x = context.get_continuous_state()
        u = self.EvalVectorInput(context, 0)[0]
        derivatives[0] = x[1]
        derivatives[1] = -self.k * x[0] - self.c * x[1] + u

    def calc_y(self, context, out):
        out[0] = context.get_continuous_state()[0]

    def calc_s(self, context, out):
        out[0] = context.get_discrete_state(0)[0]

    def update(self, context, values):
        q = context.get_continuous_state()[0]
        values.get_mutable_vector(0)[0] = context.get_discrete_state(0)[0] + q


def build_loop(k=4.0, c=0.3):
    b = dac.DiagramBuilder()
    force = b.AddNamedSystem("force", dac.Sine(0.5, 3.0, 0.0, 1))
    oscillator = b.AddNamedSystem("oscillator", Oscillator(k, c))
    logger_y = b.AddNamedSystem("logger_y", dac.VectorLogger(1, 0.005))
    logger_s = b.AddNamedSystem("logger_s", dac.VectorLogger(1))
    b.Connect(force.get_value_output_port(), oscillator.get_input_port(0))
    b.Connect(oscillator.get_output_port(0), logger_y.get_input_port())
    b.Connect(oscillator.get_output_port(1), logger_s.get_input_port())
    return b.Build("oscillator_loop"), logger_y, logger_s


@pytest.mark.parametrize("integrator", ["bdf", "rk"])
def test_same_trajectory_as_the_cpp_twin(integrator, twin, tmp_path):
    from test_primitives_py import config_named

    diagram, logger_y, logger_s = build_loop()
    simulator = dac.Simulator(diagram, None, config_named(integrator))
    simulator.AdvanceTo(3.0)
    root = simulator.get_context()
    prefix = str(tmp_path / "py")
    logger_y.WriteCsv(logger_y.GetMyContextFromRoot(root), prefix + "_y.csv")
    logger_s.WriteCsv(logger_s.GetMyContextFromRoot(root), prefix + "_s.csv")
    cpp = twin("oscillator", integrator, 3.0)
    for suffix in ("_y.csv", "_s.csv"):
        with open(prefix + suffix, "rb") as py, open(cpp + suffix, "rb") as c:
            py_bytes, cpp_bytes = py.read(), c.read()
        assert py_bytes.count(b"\n") > 100
        assert py_bytes == cpp_bytes, suffix
    assert simulator.get_statistics().discrete_updates == 301


def test_no_direct_feedthrough_from_depends_on():
    osc = Oscillator(1.0, 0.0)
    assert not osc.HasDirectFeedthrough(0, 0)

    class Through(dac.LeafSystem):
        def __init__(self):
            super().__init__()
            self.DeclareVectorInputPort("u", 1)
            self.DeclareVectorOutputPort("y", 1, lambda context, out: None)

    assert Through().HasDirectFeedthrough(0, 0)


def test_an_exception_in_python_names_the_block_and_the_message():
    class Broken(dac.LeafSystem):
        def __init__(self):
            super().__init__()
            self.DeclarePeriodicPublishEvent(0.1, 0.0, self.publish)

        def publish(self, context):
            if context.get_time() >= 0.2:
                raise ValueError("the block's own words")

    b = dac.DiagramBuilder()
    b.AddNamedSystem("broken", Broken())
    simulator = dac.Simulator(b.Build("d"))
    with pytest.raises(dac.SimulationError, match=r"'broken'.*the block's own words"):
        simulator.AdvanceTo(1.0)
    assert simulator.get_context().get_time() == pytest.approx(0.2)


def test_declarations_refused_where_they_do_not_belong():
    with pytest.raises(TypeError, match="C\\+\\+ block"):
        dac.Gain(1.0, 1).DeclareVectorInputPort("u", 1)

    class Bad(dac.LeafSystem):
        def __init__(self):
            super().__init__()
            self.DeclareVectorOutputPort("y", 1, lambda c, o: None, depends_on="q")

    with pytest.raises(ValueError, match="depends_on 'q' has 'q'"):
        Bad()

    class NoDerivatives(dac.LeafSystem):
        def __init__(self):
            super().__init__()
            self.DeclareContinuousState(np.zeros(1))

    b = dac.DiagramBuilder()
    b.AddNamedSystem("lazy", NoDerivatives())
    with pytest.raises(dac.SimulationError, match="'lazy'.*does not define DoCalcTimeDerivatives"):
        dac.Simulator(b.Build("d")).AdvanceTo(0.1)


def test_python_block_under_a_released_gil_in_a_thread():
    import threading

    diagram, logger_y, _ = build_loop()
    simulator = dac.Simulator(diagram)
    thread = threading.Thread(target=lambda: simulator.AdvanceTo(0.5))
    thread.start()
    thread.join()
    log = logger_y.GetLog(logger_y.GetMyContextFromRoot(simulator.get_context()))
    assert log.num_samples() == 101
