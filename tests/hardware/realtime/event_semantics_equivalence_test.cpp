// The Simulator and the RealtimeExecutor share one event engine: over random discrete diagrams
// they must run the same callbacks, in the same order, reading the same values, and leave the
// same state after every tick — also when a callback throws (the failing phase is discarded).
//
// The diagrams: 2…6 test blocks "b0", "b1", … in a ring (block i's input is block i−1's output;
// outputs depend on state only, so there is no algebraic loop), each with one discrete group
// (size 1…3), an abstract int64 counter and a random set of periodic (period m·h, offset j·h),
// per-step and initialization events of every action. Block 0 always has a periodic event of
// period h and offset 0, so that the Simulator (no continuous state: it jumps event to event)
// stops at every tick t_k = t0 + k·h, as the executor does (t0 = 0 for half the diagrams, a few
// ticks later for the others). Every callback appends a Record to a log of its run and every
// update writes a state that depends nonlinearly on the block's own state, its input, the tick
// and a constant of the event: reading another update's result within a phase, a missing or
// extra commit, a wrong order or a wrong time shows in the log and in the monitor's snapshots.
//
// What the two drivers must agree on (with N ticks of h, Simulator::AdvanceTo(t0 + N·h) against
// RealtimeExecutor::Run(N·h), TickSource::kExternal, both from a context at t0):
//   * the callback sequences, the Simulator's without its records at t ≥ t0 + N·h (it also runs
//     the per-step publishes and the periodic events there);
//   * the i-th monitor snapshot (the Simulator's after the step ending at t_{i+1}, the executor's
//     after tick i): every block's discrete and abstract state, exactly;
//   * with one callback made to throw at a tick t*: both throw, both leave the root context with
//     the state it had when that callback ran (the state from before its phase), the same state.
#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <exception>
#include <iostream>
#include <memory>
#include <ostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "dac/hardware/realtime/realtime_executor.h"
#include "dac/systems/analysis/simulator.h"
#include "dac/systems/framework/dependency_ticket.h"
#include "dac/systems/framework/diagram.h"
#include "dac/systems/framework/diagram_builder.h"
#include "dac/systems/framework/leaf_system.h"
#include "dac/systems/framework/state.h"
#include "dac/systems/primitives/sine.h"
#include "dac/systems/primitives/vector_logger.h"
#include "dac/systems/primitives/zero_order_hold.h"

namespace dac::hardware {
namespace {

using systems::Context;
using systems::DiscreteValues;
using systems::EventAction;
using systems::EventTrigger;
using systems::State;

constexpr double kH = 1e-3;                             // the executor's period, s
constexpr std::chrono::nanoseconds kPeriod{1'000'000};  // the same, for the executor
constexpr int kMaxTicks = 40;

// ---- the random diagram's description -----------------------------------------------------------

struct EventSpec {
  EventTrigger trigger = EventTrigger::kPeriodic;
  EventAction action = EventAction::kPublish;
  int period_ticks = 1;  ///< periodic only: the period is m·h
  int offset_ticks = 0;  ///< periodic only: the offset is j·h
};

struct BlockSpec {
  int discrete_size = 1;
  std::vector<EventSpec> events;
};

struct DiagramSpec {
  std::vector<BlockSpec> blocks;
  int ticks = 1;        ///< N
  int start_ticks = 0;  ///< the context's time at the start: t0 = s·h
  int end_tick() const { return start_ticks + ticks; }  ///< the ticks run are s … s + N − 1
};

/// The callback that throws (second property): event `event` of block `block`, at tick `tick`.
struct ThrowSpec {
  int block = -1;
  int event = -1;
  std::int64_t tick = -1;
};

std::string Describe(const DiagramSpec& spec) {
  std::ostringstream os;
  os << "N = " << spec.ticks << " ticks of h = " << kH << " s from t0 = " << spec.start_ticks
     << "h, " << spec.blocks.size() << " blocks in a ring:\n";
  for (size_t i = 0; i < spec.blocks.size(); ++i) {
    const BlockSpec& b = spec.blocks[i];
    os << "  b" << i << " (xd size " << b.discrete_size << "):";
    if (b.events.empty()) os << " no events";
    for (size_t e = 0; e < b.events.size(); ++e) {
      const EventSpec& ev = b.events[e];
      os << (e == 0 ? " " : ", ") << "#" << e << " " << systems::ToString(ev.trigger) << " "
         << systems::ToString(ev.action);
      if (ev.trigger == EventTrigger::kPeriodic)
        os << " (period " << ev.period_ticks << "h, offset " << ev.offset_ticks << "h)";
    }
    os << "\n";
  }
  return os.str();
}

std::string Describe(const ThrowSpec& t) {
  return "event #" + std::to_string(t.event) + " of b" + std::to_string(t.block) +
         " throws at tick " + std::to_string(t.tick);
}

// How rapidcheck shows them in a counterexample (found by ADL).
void showValue(const DiagramSpec& spec, std::ostream& os) { os << Describe(spec); }
void showValue(const ThrowSpec& t, std::ostream& os) { os << Describe(t); }

// ---- what a run records -------------------------------------------------------------------------

struct Record {
  double time = 0;
  std::string block;
  int event = 0;  ///< the event's index in its block's declarations
  EventTrigger trigger = EventTrigger::kPeriodic;
  EventAction action = EventAction::kPublish;
  double input = 0;          ///< u[0], as the callback read it
  double x0 = 0;             ///< the block's own xd[0], as the callback read it
  std::int64_t counter = 0;  ///< the block's own abstract state, as the callback read it
};

std::string Describe(const Record& r) {
  std::ostringstream os;
  os.precision(17);
  os << "{t = " << r.time << ", " << r.block << " #" << r.event << " "
     << systems::ToString(r.trigger) << " " << systems::ToString(r.action) << ", u = " << r.input
     << ", x0 = " << r.x0 << ", counter = " << r.counter << "}";
  return os.str();
}

/// Exactly equal (a NaN equals a NaN: a diverging state must not pass for a difference).
bool Same(double a, double b) { return a == b || (std::isnan(a) && std::isnan(b)); }

bool SameRecord(const Record& a, const Record& b) {
  return a.time == b.time && a.block == b.block && a.event == b.event && a.trigger == b.trigger &&
         a.action == b.action && Same(a.input, b.input) && Same(a.x0, b.x0) &&
         a.counter == b.counter;
}

struct BlockState {
  Eigen::VectorXd x;
  std::int64_t counter = 0;
};
using Snapshot = std::vector<BlockState>;

bool SameSnapshot(const Snapshot& a, const Snapshot& b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    if (a[i].counter != b[i].counter || a[i].x.size() != b[i].x.size()) return false;
    for (Eigen::Index k = 0; k < a[i].x.size(); ++k)
      if (!Same(a[i].x[k], b[i].x[k])) return false;
  }
  return true;
}

bool AllFinite(const Snapshot& s) {
  for (const BlockState& b : s)
    if (!b.x.allFinite()) return false;
  return true;
}

std::string Describe(const Snapshot& s) {
  std::ostringstream os;
  os.precision(17);
  for (size_t i = 0; i < s.size(); ++i) {
    os << (i == 0 ? "" : "; ") << "b" << i << ": x = [";
    for (Eigen::Index k = 0; k < s[i].x.size(); ++k) os << (k == 0 ? "" : ", ") << s[i].x[k];
    os << "], counter = " << s[i].counter;
  }
  return os.str();
}

/// The tick a time belongs to: the updates use it, so that their arithmetic is exact. Times are
/// compared exactly, bit for bit: both drivers run an event at the time the engine computes for
/// it (EventEngine::EventTime, offset + k·period), not at their own sums (t0 + k·h).
std::int64_t TickOf(double t) { return std::llround(t / kH); }

class Block;

/// Everything one run shares: the log of every callback, the diagram and root context (so that a
/// callback can read every block's state), and the failure to inject.
struct RunEnv {
  std::vector<Record> log;
  const systems::Diagram* diagram = nullptr;
  const Context* root = nullptr;
  std::vector<const Block*> blocks;
  ThrowSpec throw_spec;
  bool thrown = false;
  Snapshot at_throw;  ///< the root context's state when the injected failure was thrown
};

Snapshot TakeSnapshot(const RunEnv& env);

class Block final : public systems::LeafSystem {
 public:
  Block(const BlockSpec& spec, int index, RunEnv* env)
      : index_(index),
        env_(env),
        input_(DeclareVectorInputPort("u", 1)),
        // y depends on the state only (no direct feedthrough): the ring has no algebraic loop.
        output_(DeclareVectorOutputPort(
            "y", 1,
            [](const Context& c, Eigen::VectorXd* y) {
              (*y)[0] = c.get_discrete_state(0)[0] +
                        1e-3 * static_cast<double>(c.get_abstract_state<std::int64_t>(0) % 97);
            },
            {systems::DependencyTicket::xd(), systems::DependencyTicket::xa()})) {
    Eigen::VectorXd x0(spec.discrete_size);
    for (int k = 0; k < spec.discrete_size; ++k) x0[k] = 0.1 * (index + 1) + 0.01 * k;
    DeclareDiscreteState(x0);
    DeclareAbstractState(static_cast<std::int64_t>(index + 1));
    for (size_t i = 0; i < spec.events.size(); ++i) Declare(spec.events[i], static_cast<int>(i));
  }

  const systems::InputPortOf<Eigen::VectorXd>& input() const { return input_; }
  const systems::OutputPortOf<Eigen::VectorXd>& output() const { return output_; }

 private:
  void Declare(const EventSpec& e, int event) {
    // A constant of the event (exact in binary) that every update of it mixes in.
    const double c = 0.03125 * (1 + event + 8 * index_);
    const EventTrigger trigger = e.trigger;
    systems::PublishCallback publish = [this, event, trigger](const Context& context) {
      Note(context, event, trigger, EventAction::kPublish);
    };
    systems::DiscreteUpdateCallback discrete = [this, event, trigger, c](const Context& context,
                                                                         DiscreteValues* next) {
      Note(context, event, trigger, EventAction::kDiscreteUpdate);
      const Eigen::VectorXd& x = context.get_discrete_state(0);
      const double u = EvalVectorInput(context, input_)[0];
      const double t = static_cast<double>(TickOf(context.get_time())) * kH;
      const std::int64_t counter = context.get_abstract_state<std::int64_t>(0);
      Eigen::VectorXd& out = next->get_mutable_vector(0);
      const Eigen::Index n = x.size();
      for (Eigen::Index k = 0; k < n; ++k) {
        out[k] = 0.5 * x[k] + 0.25 * u + 0.2 * std::sin(3.0 * x[(k + 1) % n]) + 0.1 * t + c +
                 1e-3 * static_cast<double>(counter % 13);
      }
    };
    systems::UnrestrictedUpdateCallback unrestricted = [this, event, trigger, c](
                                                           const Context& context, State* next) {
      Note(context, event, trigger, EventAction::kUnrestrictedUpdate);
      const Eigen::VectorXd& x = context.get_discrete_state(0);
      const double u = EvalVectorInput(context, input_)[0];
      const std::int64_t tick = TickOf(context.get_time());
      const std::int64_t counter = context.get_abstract_state<std::int64_t>(0);
      const std::int64_t next_counter = (counter * 31 + 7 * (event + 1) + tick) % 1000003;
      Eigen::VectorXd& out = next->get_mutable_discrete_state(0);
      for (Eigen::Index k = 0; k < x.size(); ++k) {
        out[k] = 0.25 * x[k] - 0.5 * std::sin(2.0 * u) + c * static_cast<double>(tick % 5) +
                 0.01 * static_cast<double>(next_counter % 100);
      }
      next->get_mutable_abstract_state<std::int64_t>(0) = next_counter;
    };
    const double period = e.period_ticks * kH;
    const double offset = e.offset_ticks * kH;
    switch (e.trigger) {
      case EventTrigger::kPeriodic:
        switch (e.action) {
          case EventAction::kPublish:
            DeclarePeriodicPublishEvent(period, offset, std::move(publish));
            break;
          case EventAction::kDiscreteUpdate:
            DeclarePeriodicDiscreteUpdateEvent(period, offset, std::move(discrete));
            break;
          case EventAction::kUnrestrictedUpdate:
            DeclarePeriodicUnrestrictedUpdateEvent(period, offset, std::move(unrestricted));
            break;
        }
        break;
      case EventTrigger::kPerStep:
        switch (e.action) {
          case EventAction::kPublish:
            DeclarePerStepPublishEvent(std::move(publish));
            break;
          case EventAction::kDiscreteUpdate:
            DeclarePerStepDiscreteUpdateEvent(std::move(discrete));
            break;
          case EventAction::kUnrestrictedUpdate:
            DeclarePerStepUnrestrictedUpdateEvent(std::move(unrestricted));
            break;
        }
        break;
      case EventTrigger::kInitialization:
        switch (e.action) {
          case EventAction::kPublish:
            DeclareInitializationPublishEvent(std::move(publish));
            break;
          case EventAction::kDiscreteUpdate:
            DeclareInitializationDiscreteUpdateEvent(std::move(discrete));
            break;
          case EventAction::kUnrestrictedUpdate:
            DeclareInitializationUnrestrictedUpdateEvent(std::move(unrestricted));
            break;
        }
        break;
      case EventTrigger::kWitness:
        break;  // never generated
    }
  }

  /// Logs the call; throws if it is the injected failure, after a snapshot of the root context.
  void Note(const Context& context, int event, EventTrigger trigger, EventAction action) const {
    Record r;
    r.time = context.get_time();
    r.block = get_name();
    r.event = event;
    r.trigger = trigger;
    r.action = action;
    r.input = EvalVectorInput(context, input_)[0];
    r.x0 = context.get_discrete_state(0)[0];
    r.counter = context.get_abstract_state<std::int64_t>(0);
    env_->log.push_back(std::move(r));
    const ThrowSpec& t = env_->throw_spec;
    if (!env_->thrown && t.block == index_ && t.event == event &&
        TickOf(context.get_time()) == t.tick) {
      env_->thrown = true;
      // The pending updates of this phase are in the engine's buffers: the root context still
      // holds the state from before the phase.
      env_->at_throw = TakeSnapshot(*env_);
      throw std::runtime_error("injected failure in " + get_name() + " #" + std::to_string(event));
    }
  }

  int index_;
  RunEnv* env_;
  systems::InputPortOf<Eigen::VectorXd> input_;
  systems::OutputPortOf<Eigen::VectorXd> output_;
};

Snapshot TakeSnapshot(const RunEnv& env) {
  Snapshot s;
  s.reserve(env.blocks.size());
  for (const Block* block : env.blocks) {
    const Context& c = env.diagram->GetSubsystemContext(*block, *env.root);
    s.push_back({c.get_discrete_state(0), c.get_abstract_state<std::int64_t>(0)});
  }
  return s;
}

/// Builds the diagram of `spec` (a fresh instance, its blocks logging into `env`) and its context.
std::pair<std::unique_ptr<systems::Diagram>, std::unique_ptr<Context>> Build(
    const DiagramSpec& spec, RunEnv* env) {
  systems::DiagramBuilder builder;
  const int n = static_cast<int>(spec.blocks.size());
  for (int i = 0; i < n; ++i) {
    env->blocks.push_back(builder.AddNamedSystem<Block>(
        "b" + std::to_string(i), spec.blocks[static_cast<size_t>(i)], i, env));
  }
  for (int i = 0; i < n; ++i)
    builder.Connect(env->blocks[static_cast<size_t>((i + n - 1) % n)]->output(),
                    env->blocks[static_cast<size_t>(i)]->input());
  auto diagram = builder.Build("ring");
  auto context = diagram->CreateDefaultContext();
  context->SetTime(static_cast<double>(spec.start_ticks) * kH);
  env->diagram = diagram.get();
  env->root = context.get();
  return {std::move(diagram), std::move(context)};
}

// ---- the two drivers ----------------------------------------------------------------------------

struct Outcome {
  std::vector<Record> log;        ///< records of ticks < N only
  int records_at_or_after_n = 0;  ///< dropped from `log`
  std::vector<Snapshot> monitor;  ///< one per monitor call
  bool threw = false;
  bool threw_driver_error = false;  ///< SimulationError / RealtimeExecutorError
  std::string what;
  bool injected = false;  ///< the injected failure was thrown
  Snapshot at_throw;
  Snapshot final_state;  ///< the root context's state after the run (or the throw)
};

void Finish(const DiagramSpec& spec, RunEnv* env, Outcome* out) {
  for (Record& r : env->log) {
    if (TickOf(r.time) < spec.end_tick()) {
      out->log.push_back(std::move(r));
    } else {
      ++out->records_at_or_after_n;
    }
  }
  out->injected = env->thrown;
  out->at_throw = env->at_throw;
  out->final_state = TakeSnapshot(*env);
}

Outcome RunSimulator(const DiagramSpec& spec, const ThrowSpec& throw_spec) {
  Outcome out;
  RunEnv env;
  env.throw_spec = throw_spec;
  auto [diagram, context] = Build(spec, &env);
  systems::SimulatorConfig config;
  config.progress_bar = false;
  systems::Simulator simulator(*diagram, std::move(context), config);
  simulator.set_monitor([&env, &out](const Context&) {
    out.monitor.push_back(TakeSnapshot(env));
    return systems::MonitorResult::kContinue;
  });
  try {
    simulator.AdvanceTo(static_cast<double>(spec.start_ticks) * kH +
                        static_cast<double>(spec.ticks) * kH);
  } catch (const systems::SimulationError& e) {
    out.threw = out.threw_driver_error = true;
    out.what = e.what();
  } catch (const std::exception& e) {
    out.threw = true;
    out.what = e.what();
  }
  Finish(spec, &env, &out);
  return out;
}

Outcome RunExecutor(const DiagramSpec& spec, const ThrowSpec& throw_spec) {
  Outcome out;
  RunEnv env;
  env.throw_spec = throw_spec;
  auto [diagram, context] = Build(spec, &env);
  RealtimeExecutorConfig config;
  config.tick_source = TickSource::kExternal;  // free running, no sleeping
  config.realtime = RealtimeConfig::kIgnore;
  config.period = kPeriod;
  config.histogram_bins = 16;
  RealtimeExecutor executor(*diagram, std::move(context), config);
  executor.set_monitor([&env, &out](const TickInfo&, const Context&) {
    out.monitor.push_back(TakeSnapshot(env));
    return TickAction::kContinue;
  });
  try {
    executor.Run(static_cast<double>(spec.ticks) * kH);
  } catch (const RealtimeExecutorError& e) {
    out.threw = out.threw_driver_error = true;
    out.what = e.what();
  } catch (const std::exception& e) {
    out.threw = true;
    out.what = e.what();
  }
  Finish(spec, &env, &out);
  return out;
}

// ---- generators and checks ----------------------------------------------------------------------

EventSpec PickPeriodic(EventAction action) {
  EventSpec e;
  e.trigger = EventTrigger::kPeriodic;
  e.action = action;
  e.period_ticks = *rc::gen::inRange(1, 6);
  e.offset_ticks = *rc::gen::inRange(0, 5);
  return e;
}

DiagramSpec PickDiagram() {
  DiagramSpec spec;
  const int n = *rc::gen::inRange(2, 7);
  spec.ticks = *rc::gen::inRange(1, kMaxTicks + 1);
  // Half the diagrams start at t0 = 0, the others later (periodic events then start at their
  // first due time >= t0, which may be before or after their offset).
  spec.start_ticks = *rc::gen::inRange(0, 2) == 0 ? 0 : *rc::gen::inRange(1, 8);
  constexpr EventAction kActions[] = {EventAction::kUnrestrictedUpdate,
                                      EventAction::kDiscreteUpdate, EventAction::kPublish};
  for (int i = 0; i < n; ++i) {
    BlockSpec b;
    b.discrete_size = *rc::gen::inRange(1, 4);
    if (i == 0) {
      // Block 0 always has a periodic event of period h, offset 0: the Simulator then stops at
      // every tick k·h, so that its steps are the executor's ticks.
      EventSpec e;
      e.trigger = EventTrigger::kPeriodic;
      e.action = kActions[*rc::gen::inRange(0, 3)];
      b.events.push_back(e);
    }
    // A random subset of every kind: 0…2 periodic events of each action (two of one block in
    // one phase must not see each other), 0…1 per-step and initialization events of each action.
    for (EventAction action : kActions) {
      const int count = *rc::gen::inRange(0, 3);
      for (int k = 0; k < count; ++k) b.events.push_back(PickPeriodic(action));
    }
    for (EventTrigger trigger : {EventTrigger::kPerStep, EventTrigger::kInitialization}) {
      for (EventAction action : kActions) {
        if (*rc::gen::inRange(0, 2) == 1) b.events.push_back({trigger, action, 1, 0});
      }
    }
    spec.blocks.push_back(std::move(b));
  }
  return spec;
}

/// A random diagram. Every pick is full range (rapidcheck's inRange otherwise scales with the
/// test's size, and a 0/1 coin would give 0 until the last test); shrinking still goes towards the
/// smallest diagram, the fewest ticks and the fewest events.
rc::Gen<DiagramSpec> GenDiagram() { return rc::gen::resize(100, rc::gen::exec(&PickDiagram)); }

/// For every event that runs at least once in the run, the ticks (s … s + N − 1) at which it runs
/// under both drivers, as (block, event, tick).
std::vector<std::vector<ThrowSpec>> FiringTimes(const DiagramSpec& spec) {
  std::vector<std::vector<ThrowSpec>> all;
  for (size_t b = 0; b < spec.blocks.size(); ++b) {
    const auto& events = spec.blocks[b].events;
    for (size_t e = 0; e < events.size(); ++e) {
      const EventSpec& ev = events[e];
      const int block = static_cast<int>(b);
      const int event = static_cast<int>(e);
      std::vector<ThrowSpec> out;
      switch (ev.trigger) {
        case EventTrigger::kInitialization:
          out.push_back({block, event, spec.start_ticks});
          break;
        case EventTrigger::kPerStep:  // updates at t_0…t_{N−1}; publishes at t_0 (Initialize)…
          for (int k = spec.start_ticks; k < spec.end_tick(); ++k) out.push_back({block, event, k});
          break;
        case EventTrigger::kPeriodic:
          for (int k = ev.offset_ticks; k < spec.end_tick(); k += ev.period_ticks)
            if (k >= spec.start_ticks) out.push_back({block, event, k});
          break;
        case EventTrigger::kWitness:
          break;
      }
      if (!out.empty()) all.push_back(std::move(out));
    }
  }
  return all;
}

/// "" if the two logs are the same, else where they first differ (with context).
std::string CompareLogs(const std::vector<Record>& sim, const std::vector<Record>& rt) {
  const size_t n = std::min(sim.size(), rt.size());
  size_t i = 0;
  while (i < n && SameRecord(sim[i], rt[i])) ++i;
  if (i == n && sim.size() == rt.size()) return "";
  std::ostringstream os;
  os << "callback sequences differ at record " << i << " (Simulator " << sim.size()
     << " records, executor " << rt.size() << " records)\n";
  const size_t from = i >= 3 ? i - 3 : 0;
  for (size_t k = from; k < std::max(sim.size(), rt.size()) && k < i + 4; ++k) {
    os << "  [" << k << "] Simulator " << (k < sim.size() ? Describe(sim[k]) : "(none)") << "\n"
       << "  [" << k << "] executor  " << (k < rt.size() ? Describe(rt[k]) : "(none)") << "\n";
  }
  return os.str();
}

/// "" if the first `count` snapshots agree, else the first difference.
std::string CompareMonitors(const std::vector<Snapshot>& sim, const std::vector<Snapshot>& rt,
                            size_t count, int start_tick) {
  for (size_t i = 0; i < count; ++i) {
    if (!SameSnapshot(sim[i], rt[i])) {
      return "monitor snapshot " + std::to_string(i) + " (after the executor's tick at " +
             std::to_string(start_tick + static_cast<int>(i)) + "h) differs:\n  Simulator " +
             Describe(sim[i]) + "\n  executor  " + Describe(rt[i]);
    }
  }
  return "";
}

// Counts for the report (printed by ReportCounts when the tests end).
struct Counts {
  std::int64_t diagrams = 0;
  std::int64_t ticks = 0;  ///< executor ticks run (until the throw, in the second property)
  std::int64_t records = 0;
};
Counts same_callbacks_counts;
Counts rollback_counts;

RC_GTEST_PROP(EventSemanticsEquivalence, SimulatorAndExecutorRunTheSameCallbacksAndStates, ()) {
  const DiagramSpec spec = *GenDiagram();
  const Outcome sim = RunSimulator(spec, {});
  const Outcome rt = RunExecutor(spec, {});
  ++same_callbacks_counts.diagrams;
  same_callbacks_counts.ticks += spec.ticks;
  same_callbacks_counts.records += static_cast<std::int64_t>(rt.log.size());
  RC_CLASSIFY(spec.blocks.size() <= 3, "2-3 blocks");
  RC_CLASSIFY(spec.blocks.size() > 3, "4-6 blocks");
  RC_CLASSIFY(spec.start_ticks == 0, "t0 = 0");
  RC_CLASSIFY(spec.start_ticks > 0, "t0 > 0");

  if (sim.threw || rt.threw) {
    RC_FAIL("a driver threw with no failure injected: Simulator: " +
            (sim.threw ? sim.what : std::string("no")) +
            "; executor: " + (rt.threw ? rt.what : std::string("no")) + "\n" + Describe(spec));
  }
  const std::string log_diff = CompareLogs(sim.log, rt.log);
  if (!log_diff.empty()) RC_FAIL(log_diff + Describe(spec));

  const size_t n = static_cast<size_t>(spec.ticks);
  if (rt.monitor.size() != n || sim.monitor.size() != n) {
    RC_FAIL("monitor calls: Simulator " + std::to_string(sim.monitor.size()) + ", executor " +
            std::to_string(rt.monitor.size()) + ", expected " + std::to_string(n) + " each\n" +
            Describe(spec));
  }
  // (An event time an ulp below t0 + N·h is the boundary for the Simulator: no extra step.)
  const std::string monitor_diff = CompareMonitors(sim.monitor, rt.monitor, n, spec.start_ticks);
  if (!monitor_diff.empty()) RC_FAIL(monitor_diff + "\n" + Describe(spec));
  RC_ASSERT(SameSnapshot(rt.final_state, rt.monitor.back()));
  // The updates are contractions plus bounded terms: a non-finite state is a mistake of this test.
  RC_ASSERT(AllFinite(sim.final_state));
}

RC_GTEST_PROP(EventSemanticsEquivalence, AFailingCallbackRollsBackItsPhaseUnderBothDrivers, ()) {
  const DiagramSpec spec = *GenDiagram();
  // A random event (each as likely: initialization events are not drowned by per-step ones),
  // then a random tick at which it runs.
  const std::vector<std::vector<ThrowSpec>> candidates = FiringTimes(spec);
  RC_ASSERT(!candidates.empty());  // block 0's periodic event runs at every tick
  const ThrowSpec t = *rc::gen::elementOf(*rc::gen::elementOf(candidates));
  const EventSpec& failing =
      spec.blocks[static_cast<size_t>(t.block)].events[static_cast<size_t>(t.event)];
  RC_CLASSIFY(failing.trigger == EventTrigger::kPeriodic, "periodic");
  RC_CLASSIFY(failing.trigger == EventTrigger::kPerStep, "per-step");
  RC_CLASSIFY(failing.trigger == EventTrigger::kInitialization, "initialization");
  RC_CLASSIFY(failing.action == EventAction::kUnrestrictedUpdate, "unrestricted");
  RC_CLASSIFY(failing.action == EventAction::kDiscreteUpdate, "discrete");
  RC_CLASSIFY(failing.action == EventAction::kPublish, "publish");

  const Outcome sim = RunSimulator(spec, t);
  const Outcome rt = RunExecutor(spec, t);
  ++rollback_counts.diagrams;
  // The ticks the executor ran, the failing one included (none when Initialize threw).
  const bool in_initialize =
      failing.trigger == EventTrigger::kInitialization ||
      (failing.trigger == EventTrigger::kPerStep && failing.action == EventAction::kPublish &&
       t.tick == spec.start_ticks);
  rollback_counts.ticks += static_cast<std::int64_t>(rt.monitor.size()) + (in_initialize ? 0 : 1);
  rollback_counts.records += static_cast<std::int64_t>(rt.log.size());

  const std::string context = "; " + Describe(t) + " (" + systems::ToString(failing.trigger) + " " +
                              systems::ToString(failing.action) + ")\n" + Describe(spec);
  if (!sim.threw || !rt.threw || !sim.injected || !rt.injected) {
    RC_FAIL("both drivers must throw the injected failure: Simulator " +
            (sim.threw ? "threw '" + sim.what + "'" : std::string("did not throw")) +
            (sim.injected ? "" : " (injected failure not reached)") + ", executor " +
            (rt.threw ? "threw '" + rt.what + "'" : std::string("did not throw")) +
            (rt.injected ? "" : " (injected failure not reached)") + context);
  }
  if (!sim.threw_driver_error) {
    RC_FAIL("the Simulator threw '" + sim.what + "', not a SimulationError" + context);
  }
  if (!rt.threw_driver_error) {
    RC_FAIL("the executor threw '" + rt.what + "', not a RealtimeExecutorError" + context);
  }
  if (!SameSnapshot(sim.final_state, sim.at_throw)) {
    RC_FAIL(
        "Simulator: the state after the throw is not the state from before the failing "
        "phase:\n  after  " +
        Describe(sim.final_state) + "\n  before " + Describe(sim.at_throw) + context);
  }
  if (!SameSnapshot(rt.final_state, rt.at_throw)) {
    RC_FAIL(
        "executor: the state after the throw is not the state from before the failing "
        "phase:\n  after  " +
        Describe(rt.final_state) + "\n  before " + Describe(rt.at_throw) + context);
  }
  if (!SameSnapshot(sim.final_state, rt.final_state)) {
    RC_FAIL("the drivers' states after the throw differ:\n  Simulator " +
            Describe(sim.final_state) + "\n  executor  " + Describe(rt.final_state) + context);
  }
  const std::string log_diff = CompareLogs(sim.log, rt.log);
  if (!log_diff.empty()) RC_FAIL(log_diff + context);
  // Monitor calls before the throw at tick s + j: both j, none when Initialize threw; but a
  // per-step publish at t_j closes the Simulator's step that ends there before its monitor
  // runs, and opens the executor's tick j after its monitor of tick j − 1 ran: j − 1 and j.
  const size_t j = in_initialize ? 0 : static_cast<size_t>(t.tick - spec.start_ticks);
  const bool in_per_step_publish = !in_initialize && failing.trigger == EventTrigger::kPerStep &&
                                   failing.action == EventAction::kPublish;
  const size_t expected_sim = in_per_step_publish ? j - 1 : j;
  if (sim.monitor.size() != expected_sim || rt.monitor.size() != j) {
    RC_FAIL("monitor calls before the throw: Simulator " + std::to_string(sim.monitor.size()) +
            " (expected " + std::to_string(expected_sim) + "), executor " +
            std::to_string(rt.monitor.size()) + " (expected " + std::to_string(j) + ")" + context);
  }
  const std::string monitor_diff =
      CompareMonitors(sim.monitor, rt.monitor, expected_sim, spec.start_ticks);
  if (!monitor_diff.empty()) RC_FAIL(monitor_diff + context);
}

// A hold off the logger's grid, from starts where the drivers' own sums differ in the last bit:
// Sine(1, 7 rad/s) → ZeroOrderHold(3 ms, offset 2 ms) → VectorLogger(1 ms), 40 ms. Before the
// engine computed the event times, sample 29 from t0 = 0 was stamped 0.028999999999999998 by the
// Simulator and 0.029000000000000001 by the executor, and the held value differed in its last
// bit for the whole hold.
TEST(EventSemanticsEquivalence, AHoldOffTheLoggersGridLogsTheSameBitsUnderBothDrivers) {
  for (const double t0 : {0.0, 0.1, 0.37}) {
    systems::DiagramBuilder b;
    auto* sine = b.AddSystem<systems::Sine>(1.0, 7.0, 0.0, 1);
    auto* hold = b.AddSystem<systems::ZeroOrderHold>(0.003, 1, 0.002);
    auto* logger = b.AddSystem<systems::VectorLogger>(1, 0.001);
    b.Connect(sine->get_value_output_port(), hold->get_input_port());
    b.Connect(hold->get_output_port(), logger->get_input_port());
    auto diagram = b.Build();

    auto sim_context = diagram->CreateDefaultContext();
    sim_context->SetTime(t0);
    systems::SimulatorConfig sim_config;
    sim_config.progress_bar = false;
    systems::Simulator sim(*diagram, std::move(sim_context), sim_config);
    sim.AdvanceTo(t0 + 0.04);
    const auto& by_sim = logger->GetLog(sim.get_context());

    auto rt_context = diagram->CreateDefaultContext();
    rt_context->SetTime(t0);
    RealtimeExecutorConfig config;
    config.period = std::chrono::milliseconds(1);
    config.tick_source = TickSource::kExternal;
    config.realtime = RealtimeConfig::kIgnore;
    RealtimeExecutor executor(*diagram, std::move(rt_context), config);
    executor.Run(0.04);
    const auto& by_executor = logger->GetLog(executor.get_context());

    ASSERT_EQ(by_executor.num_samples(), 40) << "t0 = " << t0;
    ASSERT_EQ(by_sim.num_samples(), 41) << "t0 = " << t0;  // and the one at the boundary
    for (int k = 0; k < 40; ++k) {
      // Bit for bit: == on doubles, with %a in the message.
      EXPECT_EQ(by_sim.sample_times()[k], by_executor.sample_times()[k])
          << "t0 = " << t0 << ", sample " << k;
      EXPECT_EQ(by_sim.data()(0, k), by_executor.data()(0, k)) << "t0 = " << t0 << ", sample " << k;
    }
  }
}

TEST(EventSemanticsEquivalence, TheExecutorRefusesAStartBetweenTicks) {
  // From t = 0.0005 with a 1 ms tick every event would run half a tick late, stamped with the
  // tick's time, where the Simulator samples on time.
  systems::DiagramBuilder b;
  auto* sine = b.AddSystem<systems::Sine>(1.0, 7.0, 0.0, 1);
  auto* logger = b.AddSystem<systems::VectorLogger>(1, 0.001);
  b.Connect(sine->get_value_output_port(), logger->get_input_port());
  auto diagram = b.Build();
  auto context = diagram->CreateDefaultContext();
  context->SetTime(0.0005);
  RealtimeExecutorConfig config;
  config.period = std::chrono::milliseconds(1);
  config.realtime = RealtimeConfig::kIgnore;
  try {
    RealtimeExecutor executor(*diagram, std::move(context), config);
    ADD_FAILURE() << "a start between ticks was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("0.0005 s is not on the tick grid"), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("0.001 s"), std::string::npos) << e.what();
  }
  auto on_grid = diagram->CreateDefaultContext();
  on_grid->SetTime(0.37);
  EXPECT_NO_THROW(RealtimeExecutor(*diagram, std::move(on_grid), config));
}

// The counts, printed when the binary's tests end (ctest runs each test in a process of its own:
// each then prints its own property's counts).
class ReportCounts final : public ::testing::Environment {
 public:
  void TearDown() override {
    Print("SimulatorAndExecutorRunTheSameCallbacksAndStates", same_callbacks_counts);
    Print("AFailingCallbackRollsBackItsPhaseUnderBothDrivers", rollback_counts);
  }

 private:
  static void Print(const char* name, const Counts& c) {
    if (c.diagrams == 0) return;
    std::cout << "[ report   ] EventSemanticsEquivalence." << name << ": " << c.diagrams
              << " random diagrams (shrinking runs included), " << c.ticks << " executor ticks, "
              << c.records << " callbacks compared";
    std::cout << std::endl;
  }
};
[[maybe_unused]] const ::testing::Environment* const report_counts =
    ::testing::AddGlobalTestEnvironment(new ReportCounts);

}  // namespace
}  // namespace dac::hardware
