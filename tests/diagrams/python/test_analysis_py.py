"""The drivers from Python (analysis_py.cpp): the Simulator's configs, the GIL released while it
runs, exceptions from its callbacks; the RealtimeExecutor free-running."""

import threading
import time

import numpy as np
import pytest

import dac


def hold_loop(period=1e-3):
    b = dac.DiagramBuilder()
    sine = b.AddNamedSystem("sine", dac.Sine(1.0, 5.0, 0.0, 1))
    hold = b.AddNamedSystem("hold", dac.ZeroOrderHold(period, 1))
    integ = b.AddNamedSystem("integ", dac.Integrator(1))
    b.Connect(sine.get_value_output_port(), hold.get_input_port())
    b.Connect(hold.get_output_port(), integ.get_input_port())
    return b.Build("hold_loop"), integ


def test_configs_and_statistics():
    for scheme in (dac.IntegratorScheme.kCvodeBdf, dac.IntegratorScheme.kCvodeAdams,
                   dac.IntegratorScheme.kArkodeExplicitRk):
        diagram, _ = hold_loop()
        config = dac.SimulatorConfig()
        config.integrator = scheme
        config.progress_bar = False
        simulator = dac.Simulator(diagram, None, config)
        assert simulator.AdvanceTo(0.1) == dac.SimulatorStatus.kReachedBoundaryTime
        assert simulator.get_context().get_time() == 0.1
        assert simulator.get_statistics().discrete_updates == 101  # t = 0, 1 ms, ..., 100 ms
    assert dac.NonStiffConfig().integrator == dac.IntegratorScheme.kCvodeAdams


def test_bad_config_names_the_field():
    config = dac.SimulatorConfig()
    config.relative_tolerance = -1.0
    diagram, _ = hold_loop()
    with pytest.raises(ValueError, match="relative_tolerance"):
        dac.Simulator(diagram, None, config)
    simulator = dac.Simulator(diagram)
    with pytest.raises(ValueError, match="not finite"):
        simulator.AdvanceTo(float("nan"))


def test_a_given_context_becomes_the_simulators():
    diagram, integ = hold_loop()
    context = diagram.CreateDefaultContext()
    context.SetContinuousState(np.array([3.0]))
    simulator = dac.Simulator(diagram, context)
    del simulator  # the context's Python object keeps the simulator (its owner) alive
    assert context.get_continuous_state()[0] == 3.0
    with pytest.raises(RuntimeError, match="the context already belongs"):
        dac.Simulator(diagram, context)
    other, _ = hold_loop()
    with pytest.raises(ValueError, match="not a root context of 'hold_loop'"):
        dac.Simulator(other, diagram.CreateDefaultContext())


def test_gil_is_released_while_simulating():
    b = dac.DiagramBuilder()
    sine = b.AddNamedSystem("sine", dac.Sine(1.0, 5.0, 0.0, 1))
    logger = b.AddNamedSystem("logger", dac.VectorLogger(1, 1e-3))
    b.Connect(sine.get_value_output_port(), logger.get_input_port())
    config = dac.SimulatorConfig()
    config.target_realtime_rate = 1.0  # 0.5 s of wall time for AdvanceTo(0.5)
    config.progress_bar = False
    simulator = dac.Simulator(b.Build("paced"), None, config)
    simulator.Initialize()
    log = logger.GetLog(logger.GetMyContextFromRoot(simulator.get_context()))
    thread = threading.Thread(target=lambda: simulator.AdvanceTo(0.5))
    thread.start()
    time.sleep(0.1)
    # This thread runs Python while AdvanceTo runs only if AdvanceTo released the GIL; holding
    # it, this line would run after AdvanceTo returned, with all 501 samples logged. (The count
    # is read while the simulator appends: a read of the log's size, for this test only.)
    seen = log.num_samples()
    thread.join()
    assert log.num_samples() == 501
    assert seen < 501, "the main thread ran only after AdvanceTo returned"


def test_realtime_executor_free_running():
    b = dac.DiagramBuilder()
    sine = b.AddNamedSystem("sine", dac.Sine(1.0, 5.0, 0.0, 1))
    hold = b.AddNamedSystem("hold", dac.ZeroOrderHold(1e-3, 1))
    logger = b.AddNamedSystem("logger", dac.VectorLogger(1, 1e-3))
    b.Connect(sine.get_value_output_port(), hold.get_input_port())
    b.Connect(hold.get_output_port(), logger.get_input_port())
    diagram = b.Build("rt")
    config = dac.RealtimeExecutorConfig()
    config.tick_source = dac.TickSource.kExternal  # back to back
    config.realtime = dac.RealtimeConfig.kIgnore
    config.period_s = 1e-3
    executor = dac.RealtimeExecutor(diagram, None, config)
    assert executor.Run(0.1) == dac.ExecutorStatus.kReachedDuration
    assert executor.statistics().ticks == 100
    log = logger.GetLog(logger.GetMyContextFromRoot(executor.get_context()))
    assert log.num_samples() >= 100
    b2 = dac.DiagramBuilder()
    integ = b2.AddNamedSystem("integ", dac.Integrator(1))
    b2.FixInput(integ.get_input_port(), np.zeros(1))
    with pytest.raises(ValueError, match="integ"):
        dac.RealtimeExecutor(b2.Build("plant"), None, config)


def ramp():
    b = dac.DiagramBuilder()
    integ = b.AddNamedSystem("integ", dac.Integrator(1))
    b.FixInput(integ.get_input_port(), np.ones(1))
    return b.Build("ramp"), integ


def test_a_simulator_monitor_runs_after_every_step_and_stops_the_run():
    diagram, integ = ramp()
    config = dac.SimulatorConfig()
    config.max_step = 0.01
    simulator = dac.Simulator(diagram, None, config)
    times = []

    def monitor(context):
        times.append(context.get_time())
        if integ.GetMyContextFromRoot(context).get_continuous_state()[0] >= 0.5:
            return dac.MonitorResult.kTerminate
        return None

    simulator.set_monitor(monitor)
    assert simulator.AdvanceTo(2.0) == dac.SimulatorStatus.kReachedTermination
    t = simulator.get_context().get_time()
    assert 0.5 <= t < 0.52 and times[-1] == t
    assert len(times) == simulator.get_statistics().steps
    simulator.set_monitor(lambda context: dac.MonitorResult.kContinue)
    assert simulator.AdvanceTo(1.0) == dac.SimulatorStatus.kReachedBoundaryTime
    calls = len(times)
    simulator.set_monitor(None)
    assert simulator.AdvanceTo(1.5) == dac.SimulatorStatus.kReachedBoundaryTime
    assert len(times) == calls  # removed: not called any more
    simulator.set_monitor(lambda context: "stop")
    with pytest.raises(TypeError, match="monitor: returned a str; return a dac.MonitorResult "
                                        "or None"):
        simulator.AdvanceTo(1.6)

    def failing(context):
        raise ValueError("the monitor's own error")

    simulator.set_monitor(failing)
    with pytest.raises(ValueError, match="the monitor's own error"):
        simulator.AdvanceTo(1.7)
    with pytest.raises(TypeError, match="set_monitor: expected a callable or None, got a int"):
        simulator.set_monitor(3)


def test_a_monitor_that_holds_its_simulator_is_collected():
    import gc
    import weakref

    class Watch:
        def __init__(self, simulator):
            self.simulator = simulator  # a cycle: the simulator holds its monitor

        def __call__(self, context):
            return None

    diagram, _ = ramp()
    simulator = dac.Simulator(diagram)
    simulator.set_monitor(Watch(simulator))
    simulator.AdvanceTo(0.1)
    seen = weakref.ref(simulator)
    del simulator, diagram
    gc.collect()
    assert seen() is None


def test_an_executor_monitor_gets_each_tick_and_stops_the_run():
    b = dac.DiagramBuilder()
    sine = b.AddNamedSystem("sine", dac.Sine(1.0, 5.0, 0.0, 1))
    hold = b.AddNamedSystem("hold", dac.ZeroOrderHold(1e-3, 1))
    b.Connect(sine.get_value_output_port(), hold.get_input_port())
    diagram = b.Build("ticks")
    config = dac.RealtimeExecutorConfig()
    config.tick_source = dac.TickSource.kExternal
    config.realtime = dac.RealtimeConfig.kIgnore
    config.period_s = 1e-3
    executor = dac.RealtimeExecutor(diagram, None, config)
    ticks = []

    def monitor(info, context):
        ticks.append((info.tick, info.time, context.get_time()))
        return dac.TickAction.kStop if info.tick == 4 else dac.TickAction.kContinue

    executor.set_monitor(monitor)
    assert executor.Run(1.0) == dac.ExecutorStatus.kMonitorStopped
    assert [k for k, _, _ in ticks] == [0, 1, 2, 3, 4]
    assert all(t == pytest.approx(1e-3 * k) and t == c for k, t, c in ticks)
    assert executor.statistics().ticks == 5

    def failing(info, context):
        raise KeyError("tick " + str(info.tick))

    executor.set_monitor(failing)
    with pytest.raises(dac.RealtimeExecutorError, match="tick 5.*monitor"):
        executor.Run(1.0)
