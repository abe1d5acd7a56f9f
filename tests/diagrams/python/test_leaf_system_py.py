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


class Counter(dac.LeafSystem):
    """Every 0.1 s an unrestricted update counts in its abstract state (a dict), sets its discrete
    state to count · u and resets its continuous clock (ẋ = 1); its abstract output is
    ("ticks", count)."""

    def __init__(self):
        super().__init__()
        self.DeclareVectorInputPort("u", 1)
        self.DeclareContinuousState(np.zeros(1))
        self.DeclareDiscreteState(np.zeros(1))
        self.DeclareAbstractState({"ticks": 0, "seen": []})
        self.DeclareAbstractOutputPort("summary", ("", 0), self.summary, depends_on="a")
        self.DeclarePeriodicUnrestrictedUpdateEvent(0.1, 0.0, self.update)

    def DoCalcTimeDerivatives(self, context, derivatives):
        derivatives[:] = 1.0

    def update(self, context, state):
        s = state.get_mutable_abstract_state(0)  # the next state's own copy: change it in place
        s["ticks"] += 1
        s["seen"].append(round(context.get_time(), 9))
        state.get_mutable_discrete_state(0)[:] = s["ticks"] * self.EvalVectorInput(context, 0)
        state.get_mutable_continuous_state()[:] = 0.0

    def summary(self, context):
        return ("ticks", context.get_abstract_state(0)["ticks"])


class Reader(dac.LeafSystem):
    """An abstract input of (name, count) tuples → count."""

    def __init__(self):
        super().__init__()
        self.DeclareAbstractInputPort("summary", ("", 0))
        self.DeclareVectorOutputPort("count", 1, self.calc)

    def calc(self, context, out):
        out[:] = self.EvalAbstractInput(context, 0)[1]


def counter_loop():
    b = dac.DiagramBuilder()
    u = b.AddNamedSystem("u", dac.ConstantVectorSource(np.array([2.0])))
    counter = b.AddNamedSystem("counter", Counter())
    reader = b.AddNamedSystem("reader", Reader())
    logger = b.AddNamedSystem("logger", dac.VectorLogger(1, 0.05, 0.025))
    b.Connect(u.get_output_port(), counter.get_input_port())
    b.Connect(counter.get_output_port(), reader.get_input_port())
    b.Connect(reader.get_output_port(), logger.get_input_port())
    return b.Build("counter_loop"), counter, logger


def test_abstract_state_and_unrestricted_updates_follow_their_trajectory():
    diagram, counter, logger = counter_loop()
    simulator = dac.Simulator(diagram)
    simulator.AdvanceTo(0.55)
    root = simulator.get_context()
    context = counter.GetMyContextFromRoot(root)
    assert context.get_abstract_state(0) == {"ticks": 6, "seen": [0.0, 0.1, 0.2, 0.3, 0.4, 0.5]}
    assert context.get_discrete_state(0)[0] == 12.0            # 6 ticks · u = 2
    assert context.get_continuous_state()[0] == pytest.approx(0.05, abs=1e-12)  # reset at 0.5
    log = logger.GetLog(logger.GetMyContextFromRoot(root))
    # count read through the abstract port at 0.025, 0.075, ...: one more tick every 0.1 s
    np.testing.assert_array_equal(log.data()[0], [1, 1, 2, 2, 3, 3, 4, 4, 5, 5, 6])
    assert simulator.get_statistics().unrestricted_updates == 6


def test_a_cloned_context_owns_its_objects():
    diagram, counter, _ = counter_loop()
    simulator = dac.Simulator(diagram)
    simulator.AdvanceTo(0.25)
    root_clone = simulator.get_context().Clone()
    clone = counter.GetMyContextFromRoot(root_clone)
    simulator.AdvanceTo(0.45)
    assert clone.get_abstract_state(0)["ticks"] == 3  # a deep copy: the run went on without it
    assert counter.GetMyContextFromRoot(simulator.get_context()).get_abstract_state(0)[
        "ticks"] == 5
    clone.SetAbstractState(0, {"ticks": 40, "seen": []})
    assert clone.get_abstract_state(0)["ticks"] == 40


def test_abstract_inputs_are_fixed_from_python():
    reader = Reader()
    context = reader.CreateDefaultContext()
    reader.get_input_port().FixValue(context, ("fixed", 7))
    assert reader.get_output_port().Eval(context)[0] == 7.0
    assert reader.get_input_port().Eval(context) == ("fixed", 7)


def test_wrong_types_raise_naming_the_port_or_state():
    reader = Reader()
    reader.set_name("reader")
    with pytest.raises(TypeError, match="FixValue: input 'summary' of 'reader': expected a "
                                        "tuple, got a int"):
        reader.get_input_port().FixValue(reader.CreateDefaultContext(), 3)
    counter = Counter()
    counter.set_name("counter")
    with pytest.raises(TypeError, match="abstract state 0 of 'counter': expected a dict, got a "
                                        "str"):
        counter.CreateDefaultContext().SetAbstractState(0, "x")

    class WrongOutput(Counter):
        def summary(self, context):
            return [1]

    block = WrongOutput()
    block.set_name("wrong_output")
    context = block.CreateDefaultContext()
    block.get_input_port().FixValue(context, np.ones(1))
    with pytest.raises(TypeError, match="output 'summary' of 'wrong_output': calc returned: "
                                        "expected a tuple, got a list"):
        block.get_output_port().Eval(context)

    class WrongUpdate(Counter):
        def update(self, context, state):
            state.SetAbstractState(0, 5)

    b = dac.DiagramBuilder()
    u = b.AddSystem(dac.ConstantVectorSource(np.ones(1)))
    wrong = b.AddNamedSystem("wrong_update", WrongUpdate())
    b.Connect(u.get_output_port(), wrong.get_input_port())
    with pytest.raises(dac.SimulationError, match="unrestricted update of 'wrong_update'.*"
                                                  "abstract state 0 of 'wrong_update': expected a "
                                                  "dict, got a int"):
        dac.Simulator(b.Build()).AdvanceTo(0.3)

    class FloatInput(dac.LeafSystem):
        def __init__(self):
            super().__init__()
            self.DeclareAbstractInputPort("x", 1.0)

    b = dac.DiagramBuilder()
    source = b.AddNamedSystem("counter", Counter())
    sink = b.AddNamedSystem("sink", FloatInput())
    with pytest.raises(TypeError, match="output 'summary' of 'counter' carries a tuple, input "
                                        "'x' of 'sink' a float"):
        b.Connect(source.get_output_port(), sink.get_input_port())


def test_the_objects_in_abstract_state_are_freed_with_their_context():
    import gc
    import weakref

    class Payload:
        pass

    class Holder(dac.LeafSystem):
        def __init__(self, payload):
            super().__init__()
            self.DeclareAbstractState(payload)

    payload = Payload()
    seen = weakref.ref(payload)
    for _ in range(200):
        b = dac.DiagramBuilder()
        b.AddSystem(Holder(payload))
        simulator = dac.Simulator(b.Build())
        simulator.AdvanceTo(0.01)
    del b, simulator, payload
    gc.collect()
    assert seen() is None


class Ball(dac.LeafSystem):
    """python_twin.cpp's Ball: dropped from 1 m, ḣ = v, v̇ = −9.81; the witness h (falling
    through zero) bounces it (v → −0.8 v) and records [bounces, time of the last]."""

    def __init__(self, with_publish=False):
        super().__init__()
        self.DeclareContinuousState(np.array([1.0, 0.0]))
        self.DeclareDiscreteState(np.zeros(2))
        self.DeclareVectorOutputPort("x", 2, self.calc_x, depends_on="x")
        self.DeclareVectorOutputPort("bounces", 2, self.calc_b, depends_on="d")
        self.DeclareWitnessFunction("ground", dac.WitnessDirection.kPositiveThenNonPositive,
                                    self.height, unrestricted_update=self.bounce)
        self.apexes = []
        if with_publish:  # the apex: v falling through zero, a publish
            self.DeclareWitnessFunction(
                "apex", dac.WitnessDirection.kPositiveThenNonPositive,
                lambda context: context.get_continuous_state()[1],
                publish=lambda context: self.apexes.append(context.get_time()))

    def DoCalcTimeDerivatives(self, context, derivatives):
        x = context.get_continuous_state()
        derivatives[0] = x[1]
        derivatives[1] = -9.81

    def height(self, context):
        return context.get_continuous_state()[0]

    def bounce(self, context, state):
        v = context.get_continuous_state()[1]
        state.get_mutable_continuous_state()[1] = -0.8 * v
        record = state.get_mutable_discrete_state(0)
        record[0] = context.get_discrete_state(0)[0] + 1.0
        record[1] = context.get_time()

    def calc_x(self, context, out):
        out[:] = context.get_continuous_state()

    def calc_b(self, context, out):
        out[:] = context.get_discrete_state(0)


def ball_loop(ball):
    b = dac.DiagramBuilder()
    ball = b.AddNamedSystem("ball", ball)
    logger_x = b.AddNamedSystem("logger_x", dac.VectorLogger(2))
    logger_b = b.AddNamedSystem("logger_b", dac.VectorLogger(2))
    b.Connect(ball.get_output_port(0), logger_x.get_input_port())
    b.Connect(ball.get_output_port(1), logger_b.get_input_port())
    return b.Build("bouncing_ball"), logger_x, logger_b


@pytest.mark.parametrize("integrator", ["bdf", "rk"])
def test_witness_crossings_are_the_cpp_twins_bit_for_bit(integrator, twin, tmp_path):
    from test_primitives_py import config_named

    diagram, logger_x, logger_b = ball_loop(Ball())
    simulator = dac.Simulator(diagram, None, config_named(integrator))
    simulator.AdvanceTo(2.0)
    root = simulator.get_context()
    record = logger_b.GetLog(logger_b.GetMyContextFromRoot(root)).data()[:, -1]
    # bounces at t1 = √(2/g) and then every 2 · 0.8^k · g t1 / g: 0.4515, 1.1740, 1.7520 s
    t1 = np.sqrt(2 / 9.81)
    assert record[0] == 3 and record[1] == pytest.approx(t1 * (1 + 2 * 0.8 + 2 * 0.64), abs=1e-5)
    assert simulator.get_statistics().root_crossings == 3
    prefix = str(tmp_path / "py")
    logger_x.WriteCsv(logger_x.GetMyContextFromRoot(root), prefix + "_x.csv")
    logger_b.WriteCsv(logger_b.GetMyContextFromRoot(root), prefix + "_b.csv")
    cpp = twin("ball", integrator, 2.0)
    for suffix in ("_x.csv", "_b.csv"):
        with open(prefix + suffix, "rb") as py, open(cpp + suffix, "rb") as c:
            py_bytes, cpp_bytes = py.read(), c.read()
        assert py_bytes.count(b"\n") > 20
        assert py_bytes == cpp_bytes, suffix


def test_a_witness_publishes_and_bad_witnesses_are_named():
    ball = Ball(with_publish=True)
    diagram, _, _ = ball_loop(ball)
    dac.Simulator(diagram).AdvanceTo(1.5)
    # the apexes after the bounces: at t1 + 0.8 t1, then t1 + 1.6 t1 + 0.64 t1
    t1 = np.sqrt(2 / 9.81)
    np.testing.assert_allclose(ball.apexes, [1.8 * t1, 3.24 * t1], atol=1e-5)

    class Both(dac.LeafSystem):
        def __init__(self, **events):
            super().__init__()
            self.DeclareContinuousState(np.ones(1))
            self.DeclareWitnessFunction("w", dac.WitnessDirection.kCrossesZero,
                                        lambda context: "high", **events)

        def DoCalcTimeDerivatives(self, context, derivatives):
            derivatives[:] = -1.0

    with pytest.raises(ValueError, match="witness 'w' of '.*' needs exactly one of publish= "
                                         "and unrestricted_update="):
        Both()
    with pytest.raises(ValueError, match="needs exactly one"):
        Both(publish=print, unrestricted_update=print)
    block = Both(publish=print)
    block.set_name("bad_witness")
    with pytest.raises(dac.SimulationError, match="witness 'w' of 'bad_witness' returned a str, "
                                                  "not a float"):
        dac.Simulator(block).AdvanceTo(0.1)


class FieldProbe(dac.LeafSystem):
    """A C++ block's abstract output in a Python block: f at a point of the field it reads."""

    def __init__(self, point):
        super().__init__()
        self.point = np.asarray(point, dtype=float)
        self.DeclareAbstractInputPort("field", dac.ImplicitField(
            dac.PointCloud(np.zeros((1, 3))), dac.ImplicitFieldOptions(0.02, 0.01)))
        self.DeclareVectorOutputPort("f", 1, self.calc)

    def calc(self, context, out):
        out[0] = self.EvalAbstractInput(context, 0).Value(self.point)


def test_a_python_block_reads_a_cpp_blocks_abstract_output():
    points = np.array([[0.0, 0.0, 0.0], [0.01, 0.0, 0.0], [0.0, 0.012, 0.003]])
    options = dac.ImplicitFieldOptions(0.02, 0.01)
    b = dac.DiagramBuilder()
    source = b.AddNamedSystem("surface", dac.PointCloudSource(dac.PointCloud(points)))
    field = b.AddNamedSystem("field", dac.MetaballField(options))
    probe = b.AddNamedSystem("probe", FieldProbe([0.002, 0.001, 0.004]))
    b.Connect(source.get_cloud_output_port(), field.get_cloud_input_port())
    b.Connect(field.get_field_output_port(), probe.get_input_port())
    diagram = b.Build("probe")
    f = probe.get_output_port().Eval(probe.GetMyContextFromRoot(diagram.CreateDefaultContext()))
    expected = dac.ImplicitField(dac.PointCloud(points), options).Value(
        np.array([0.002, 0.001, 0.004]))
    assert f[0] == expected and np.isfinite(f[0])
    b = dac.DiagramBuilder()
    source = b.AddNamedSystem("surface", dac.PointCloudSource(dac.PointCloud(points)))
    probe = b.AddNamedSystem("probe", FieldProbe([0.0, 0.0, 0.0]))
    with pytest.raises(RuntimeError, match="output 'cloud' of 'surface'.*input 'field' of 'probe'"
                                           "|input 'field' of 'probe'.*output 'cloud' of 'surface'"):
        b.Connect(source.get_cloud_output_port(), probe.get_input_port())
    with pytest.raises(TypeError, match="FixValue: input 'field' of 'probe': expected a "
                                        ".*ImplicitField, got a PointCloud"):
        probe.get_input_port().FixValue(probe.CreateDefaultContext(), dac.PointCloud(points))
