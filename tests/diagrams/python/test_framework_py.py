"""The framework from Python (framework_py.cpp): building, contexts, ownership, errors."""

import gc
import weakref

import numpy as np
import pytest

import dac


def small_diagram():
    b = dac.DiagramBuilder()
    src = b.AddNamedSystem("src", dac.ConstantVectorSource(np.array([1.0, 2.0])))
    gain = b.AddNamedSystem("gain", dac.Gain(3.0, 2))
    b.Connect(src.get_output_port(), gain.get_input_port())
    b.ExportOutput(gain.get_output_port(), "y")
    return b.Build("small"), src, gain


def test_build_evaluate_and_graphviz():
    diagram, src, gain = small_diagram()
    assert diagram.num_subsystems() == 2
    assert diagram.GetSubsystemByName("gain") is gain  # the same Python object
    context = diagram.CreateDefaultContext()
    np.testing.assert_array_equal(diagram.get_output_port(0).Eval(context), [3.0, 6.0])
    gain_context = diagram.GetSubsystemContext(gain, context)
    np.testing.assert_array_equal(gain.get_input_port().Eval(gain_context), [1.0, 2.0])
    dot = diagram.GetGraphvizString()
    assert "digraph" in dot and "gain" in dot and "src" in dot


def test_context_state_as_numpy():
    b = dac.DiagramBuilder()
    integ = b.AddNamedSystem("integ", dac.Integrator(np.array([1.0, -1.0])))
    hold = b.AddNamedSystem("hold", dac.ZeroOrderHold(0.1, np.array([5.0, 6.0])))
    b.Connect(integ.get_output_port(), hold.get_input_port())
    b.FixInput(integ.get_input_port(), np.array([0.5, 0.5]))
    diagram = b.Build()
    context = diagram.CreateDefaultContext()
    x = context.get_continuous_state()
    assert isinstance(x, np.ndarray) and x.dtype == np.float64
    np.testing.assert_array_equal(x, [1.0, -1.0])
    context.SetContinuousState(np.array([2.0, 3.0]))
    np.testing.assert_array_equal(context.get_continuous_state(), [2.0, 3.0])
    hold_context = diagram.GetMutableSubsystemContext(hold, context)
    np.testing.assert_array_equal(hold_context.get_discrete_state(0), [5.0, 6.0])
    hold_context.SetDiscreteState(0, np.array([7.0, 8.0]))
    np.testing.assert_array_equal(hold.get_output_port().Eval(hold_context), [7.0, 8.0])
    context.SetTime(0.25)
    assert context.get_time() == 0.25


# --- bad input: a Python exception naming the thing at fault, never a crash --------------------

def test_wrong_sized_array_names_the_port():
    b = dac.DiagramBuilder()
    gain = b.AddNamedSystem("gain", dac.Gain(1.0, 2))
    with pytest.raises(ValueError, match=r"input 'u' of 'gain'.*size 2, got size 3"):
        b.FixInput(gain.get_input_port(), np.zeros(3))


def test_wrong_sized_state_names_the_system():
    b = dac.DiagramBuilder()
    integ = b.AddNamedSystem("integ", dac.Integrator(2))
    b.FixInput(integ.get_input_port(), np.zeros(2))
    context = b.Build("d").CreateDefaultContext()
    with pytest.raises(ValueError, match=r"SetContinuousState of 'd'.*size 2, got size 5"):
        context.SetContinuousState(np.zeros(5))


def test_nan_names_the_entry():
    b = dac.DiagramBuilder()
    i = b.AddNamedSystem("integ", dac.Integrator(2))
    with pytest.raises(ValueError, match=r"input 'u' of 'integ': entry \[1\] is nan"):
        b.FixInput(i.get_input_port(), np.array([0.0, np.nan]))
    b.FixInput(i.get_input_port(), np.zeros(2))
    context = b.Build("d").CreateDefaultContext()
    with pytest.raises(ValueError, match=r"SetContinuousState of 'd': entry \[0\] is inf"):
        context.SetContinuousState(np.array([np.inf, 0.0]))
    with pytest.raises(ValueError, match="ConstantVectorSource"):
        dac.ConstantVectorSource(np.array([np.nan]))


def test_missing_port_and_unconnected_input():
    b = dac.DiagramBuilder()
    gain = b.AddNamedSystem("gain", dac.Gain(1.0, 2))
    with pytest.raises(IndexError, match=r"'gain' has no input port 'nope' \(its inputs: 'u'\)"):
        gain.GetInputPort("nope")
    with pytest.raises(IndexError):
        gain.get_input_port(3)
    with pytest.raises(RuntimeError, match=r"input 'u' of 'gain'"):
        b.Build("unfinished")


def test_connect_size_mismatch_names_both():
    b = dac.DiagramBuilder()
    src = b.AddNamedSystem("src", dac.ConstantVectorSource(np.zeros(3)))
    gain = b.AddNamedSystem("gain", dac.Gain(1.0, 2))
    with pytest.raises(RuntimeError, match=r"'src'.*'gain'|'gain'.*'src'"):
        b.Connect(src.get_output_port(), gain.get_input_port())


def test_a_system_is_added_once():
    gain = dac.Gain(1.0, 1)
    b = dac.DiagramBuilder()
    b.AddNamedSystem("g", gain)
    with pytest.raises(RuntimeError, match="system 'g' already belongs"):
        dac.DiagramBuilder().AddSystem(gain)
    with pytest.raises(RuntimeError, match="already belongs"):
        gain.set_name("other")


def test_not_a_system():
    with pytest.raises(TypeError, match="expected a dac.System, got int"):
        dac.DiagramBuilder().AddSystem(42)


# --- reference counting --------------------------------------------------------------------------

def test_diagram_outlives_the_builder_and_its_python_objects():
    def make():
        diagram, _, _ = small_diagram()
        return diagram

    diagram = make()
    gc.collect()
    context = diagram.CreateDefaultContext()
    np.testing.assert_array_equal(diagram.get_output_port(0).Eval(context), [3.0, 6.0])


def test_a_system_keeps_its_diagram_alive():
    diagram, src, gain = small_diagram()
    watch = weakref.ref(diagram)
    context = diagram.CreateDefaultContext()
    del diagram
    gc.collect()
    assert watch() is not None  # held by the system's owner link and by the context
    assert gain.get_name() == "gain"
    np.testing.assert_array_equal(gain.get_output_port().Eval(watch().GetSubsystemContext(gain, context)),
                                  [3.0, 6.0])
    del context, gain
    gc.collect()
    assert watch() is not None  # `src` still holds it
    del src
    gc.collect()
    assert watch() is None  # and freed once nothing holds it


def rss_kib():
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * 4


def test_no_leak_over_ten_thousand_builds():
    class Twice(dac.LeafSystem):
        def __init__(self):
            super().__init__()
            self.DeclareVectorInputPort("u", 1)
            self.DeclareVectorOutputPort("y", 1, self.calc)

        def calc(self, context, out):
            out[:] = 2 * self.EvalVectorInput(context, 0)

    alive = []

    def build():
        b = dac.DiagramBuilder()
        src = b.AddSystem(dac.ConstantVectorSource(np.ones(1)))
        twice = b.AddSystem(Twice())
        alive.append(weakref.ref(twice))
        b.Connect(src.get_output_port(), twice.get_input_port())
        b.ExportOutput(twice.get_output_port())
        diagram = b.Build()
        assert diagram.get_output_port(0).Eval(diagram.CreateDefaultContext())[0] == 2.0

    for _ in range(500):  # warm-up: allocator pools, pybind11's type caches
        build()
    gc.collect()
    before = rss_kib()
    for _ in range(10_000):
        build()
    gc.collect()
    grown = rss_kib() - before
    assert sum(1 for r in alive if r() is not None) == 0
    assert grown < 4096, f"RSS grew by {grown} KiB over 10^4 builds"


def test_fix_value_names_the_port_for_a_wrong_vector():
    integ = dac.Integrator(2)
    integ.set_name("integ")
    context = integ.CreateDefaultContext()
    with pytest.raises(TypeError, match="FixValue: input 'u' of 'integ': expected a vector of "
                                        "size 2, got a str"):
        integ.get_input_port().FixValue(context, "fast")
    with pytest.raises(ValueError, match="FixValue: input 'u' of 'integ': expected a vector of "
                                         "size 2, got size 3"):
        integ.get_input_port().FixValue(context, np.zeros(3))
    integ.get_input_port().FixValue(context, [1.0, 2.0])
    np.testing.assert_array_equal(integ.get_input_port().Eval(context), [1.0, 2.0])
