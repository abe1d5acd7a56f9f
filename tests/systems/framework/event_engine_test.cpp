#include "dac/systems/framework/event_engine.h"

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "dac/systems/framework/diagram_builder.h"
#include "dac/systems/framework/leaf_system.h"
#include "test_systems.h"

namespace dac::systems {
namespace {

/// Records the order of its events in a shared log; x counts its discrete updates.
class Recorder final : public LeafSystem {
 public:
  Recorder(std::vector<std::string>* log, double period, double offset = 0.0) {
    DeclareDiscreteState(1);
    DeclareAbstractState(std::string("none"));
    DeclarePeriodicPublishEvent(period, offset, [this, log](const Context& c) {
      log->push_back(get_name() + ":publish x=" + std::to_string(c.get_discrete_state(0)[0]) +
                     " a=" + c.get_abstract_state<std::string>(0));
    });
    DeclarePeriodicDiscreteUpdateEvent(
        period, offset, [this, log](const Context& c, DiscreteValues* next) {
          log->push_back(get_name() + ":discrete a=" + c.get_abstract_state<std::string>(0));
          next->get_mutable_vector(0)[0] = c.get_discrete_state(0)[0] + 1;
        });
    // A second discrete update reading the same (old) state: the phase sees state from before it.
    DeclarePeriodicDiscreteUpdateEvent(period, offset, [](const Context& c, DiscreteValues* next) {
      next->get_mutable_vector(0)[0] = c.get_discrete_state(0)[0] + 1;
    });
    DeclarePeriodicUnrestrictedUpdateEvent(
        period, offset, [this, log](const Context& c, State* next) {
          log->push_back(get_name() + ":unrestricted");
          next->get_mutable_abstract_state<std::string>(0) =
              "t" + std::to_string(static_cast<int>(std::lround(c.get_time() * 1000)));
        });
    DeclareInitializationPublishEvent(
        [this, log](const Context&) { log->push_back(get_name() + ":init"); });
  }
};

class Thrower final : public LeafSystem {
 public:
  explicit Thrower(double throw_at) {
    DeclareDiscreteState(1);
    DeclarePeriodicDiscreteUpdateEvent(
        0.001, 0.0, [throw_at](const Context& c, DiscreteValues* next) {
          next->get_mutable_vector(0)[0] = c.get_discrete_state(0)[0] + 1;
          if (c.get_time() >= throw_at) throw std::runtime_error("boom");
        });
  }
};

TEST(EventEngine, RunsUnrestrictedThenDiscreteThenPublishAndCommitsBetweenPhases) {
  std::vector<std::string> log;
  Recorder recorder(&log, 0.001);
  recorder.set_name("r");
  auto context = recorder.CreateDefaultContext();
  EventEngine engine(recorder, context.get());
  engine.RunInitializationEvents();
  EXPECT_EQ(log, std::vector<std::string>{"r:init"});
  log.clear();
  context->SetTime(0.0);
  EXPECT_EQ(engine.RunPeriodicEventsDue(), 4);
  // The discrete update sees the unrestricted update's commit; the publish sees x = 1, not 2:
  // both discrete updates read the state from before the phase.
  EXPECT_EQ(log, (std::vector<std::string>{"r:unrestricted", "r:discrete a=t0",
                                           "r:publish x=1.000000 a=t0"}));
  EXPECT_EQ(engine.statistics().unrestricted_updates, 1);
  EXPECT_EQ(engine.statistics().discrete_updates, 2);
  EXPECT_EQ(engine.statistics().publishes, 2);  // the initialization publish and this one
  EXPECT_DOUBLE_EQ(engine.NextPeriodicEventTime(), 0.001);
}

TEST(EventEngine, RunsNothingBeforeTheNextDueTime) {
  std::vector<std::string> log;
  Recorder recorder(&log, 0.002, 0.001);
  auto context = recorder.CreateDefaultContext();
  EventEngine engine(recorder, context.get());
  context->SetTime(0.0005);
  EXPECT_EQ(engine.RunPeriodicEventsDue(), 0);
  EXPECT_TRUE(log.empty());
  context->SetTime(0.001);
  EXPECT_EQ(engine.RunPeriodicEventsDue(), 4);
  EXPECT_DOUBLE_EQ(engine.NextPeriodicEventTime(), 0.003);
}

TEST(EventEngine, AJumpOverSeveralDueTimesRunsOnceAndCountsTheSkippedOnes) {
  std::vector<std::string> log;
  Recorder recorder(&log, 0.001);
  auto context = recorder.CreateDefaultContext();
  EventEngine engine(recorder, context.get());
  context->SetTime(0.0);
  engine.RunPeriodicEventsDue();
  context->SetTime(0.0045);  // due at 1, 2, 3, 4 ms: runs once
  engine.RunPeriodicEventsDue();
  EXPECT_DOUBLE_EQ(context->get_discrete_state(0)[0], 2.0);
  EXPECT_EQ(engine.statistics().skipped_event_times, 3 * 4);  // three times, four events
  EXPECT_DOUBLE_EQ(engine.NextPeriodicEventTime(), 0.005);
}

TEST(EventEngine, ScheduleStartsAtTheFirstDueTimeNotBeforeTheContextTime) {
  std::vector<std::string> log;
  Recorder recorder(&log, 0.001);
  auto context = recorder.CreateDefaultContext();
  context->SetTime(0.0101);
  EventEngine engine(recorder, context.get());
  EXPECT_DOUBLE_EQ(engine.NextPeriodicEventTime(), 0.011);
  context->SetTime(0.003);
  engine.ResetPeriodicSchedule();
  EXPECT_DOUBLE_EQ(engine.NextPeriodicEventTime(), 0.003);
}

TEST(EventEngine, AnExceptionDiscardsThePhaseAndNamesTheLeaf) {
  DiagramBuilder builder;
  builder.AddNamedSystem<Thrower>("fine", 1.0);
  auto* bad = builder.AddNamedSystem<Thrower>("bad", 0.002);
  auto diagram = builder.Build("d");
  auto context = diagram->CreateDefaultContext();
  EventEngine engine(*diagram, context.get());
  for (int k = 0; k < 2; ++k) {
    context->SetTime(0.001 * k);
    engine.RunPeriodicEventsDue();
  }
  EXPECT_EQ(engine.active_leaf(), nullptr);
  context->SetTime(0.002);
  EXPECT_THROW(engine.RunPeriodicEventsDue(), std::runtime_error);
  EXPECT_EQ(engine.active_leaf(), bad);
  EXPECT_EQ(engine.active_action(), EventAction::kDiscreteUpdate);
  EXPECT_EQ(engine.DescribeActiveEvent(), "the periodic discrete update of 'bad' (in 'd')");
  // Neither leaf's update of the failed phase was committed.
  EXPECT_DOUBLE_EQ(context->get_subcontext(0).get_discrete_state(0)[0], 2.0);
  EXPECT_DOUBLE_EQ(context->get_subcontext(1).get_discrete_state(0)[0], 2.0);
}

TEST(EventEngine, ListsTheLeavesWithContinuousStateAndChecksInputs) {
  DiagramBuilder builder;
  builder.AddNamedSystem<test::FirstOrder>("plant", -1.0, 1.0, 0.0, false);
  auto* gain = builder.AddNamedSystem<test::CountingGain>("gain", 1);
  builder.ExportInput(gain->get_input_port(0), "u");
  auto diagram = builder.Build("d");
  auto context = diagram->CreateDefaultContext();
  EventEngine engine(*diagram, context.get());
  const auto continuous = engine.LeavesWithContinuousState();
  ASSERT_EQ(continuous.size(), 1u);
  EXPECT_EQ(continuous[0]->get_name(), "plant");
  try {
    diagram->ThrowIfAnyInputMissing(*context);
    FAIL() << "expected std::logic_error";
  } catch (const std::logic_error& e) {
    EXPECT_NE(std::string(e.what()).find("gain"), std::string::npos) << e.what();
  }
}

TEST(EventEngine, RejectsAContextOfAnotherSystem) {
  std::vector<std::string> log;
  Recorder a(&log, 0.001), b(&log, 0.001);
  auto context = a.CreateDefaultContext();
  EXPECT_THROW(EventEngine(b, context.get()), std::invalid_argument);
}

// The engine sees the diagram only through System::GetEvents: a nested diagram hands over its
// leaves depth first, each bound to its own context.
TEST(EventEngine, CollectsTheLeavesOfNestedDiagramsDepthFirstWithTheirContexts) {
  std::vector<std::string> log;
  DiagramBuilder inner_builder;
  inner_builder.AddNamedSystem<Recorder>("b", &log, 0.002);
  inner_builder.AddNamedSystem<Recorder>("c", &log, 0.003);
  DiagramBuilder builder;
  builder.AddNamedSystem<Recorder>("a", &log, 0.004);
  builder.AddSystem(inner_builder.Build("inner"));
  builder.AddNamedSystem<Recorder>("d", &log, 0.005);
  auto diagram = builder.Build("outer");
  auto context = diagram->CreateDefaultContext();
  EventEngine engine(*diagram, context.get());
  ASSERT_EQ(engine.num_leaves(), 4);
  const std::vector<std::string> names = {"a", "b", "c", "d"};
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(engine.leaf(i).get_name(), names[static_cast<size_t>(i)]);
    const auto& leaf = engine.collection().leaves[static_cast<size_t>(i)];
    EXPECT_EQ(&leaf.context->system(), leaf.system);
  }
  EXPECT_EQ(engine.periodic_events().size(), 16u);    // four periodic events each
  EXPECT_EQ(engine.collection().events.size(), 20u);  // and one initialization event
  // The next update time, asked of the diagram, is its subsystems' earliest.
  context->SetTime(0.0);
  EXPECT_DOUBLE_EQ(diagram->CalcNextUpdateTime(*context), 0.002);
  context->SetTime(0.0041);
  EXPECT_DOUBLE_EQ(diagram->CalcNextUpdateTime(*context), 0.005);
  context->SetTime(0.006);  // strictly after: 0.006 is due now, not next
  EXPECT_DOUBLE_EQ(diagram->CalcNextUpdateTime(*context), 0.008);
}

// A Diagram's derivatives are its subsystems', each in its own segment of the vector.
TEST(EventEngine, TheDiagramDispatchesTimeDerivativesToItsSubsystems) {
  DiagramBuilder builder;
  builder.AddNamedSystem<test::FirstOrder>("p1", -1.0, 0.0, 2.0, false);
  builder.AddNamedSystem<test::Constant>("no_state", Eigen::VectorXd::Ones(1));
  builder.AddNamedSystem<test::FirstOrder>("p2", -3.0, 0.0, 5.0, false);
  auto diagram = builder.Build("d");
  auto context = diagram->CreateDefaultContext();
  Eigen::VectorXd xdot(2);
  diagram->CalcTimeDerivatives(*context, xdot);
  EXPECT_DOUBLE_EQ(xdot[0], -2.0);
  EXPECT_DOUBLE_EQ(xdot[1], -15.0);
  EventEngine engine(*diagram, context.get());
  EXPECT_EQ(engine.LeafOfContinuousState(1)->get_name(), "p2");
  EXPECT_EQ(engine.LeafOfContinuousState(2), nullptr);
}

/// A witness with an unrestricted update and one with a publish.
class WitnessBlock final : public LeafSystem {
 public:
  explicit WitnessBlock(std::vector<std::string>* log) {
    DeclareDiscreteState(1);
    DeclareWitnessFunction(
        "up", WitnessDirection::kCrossesZero, [](const Context& c) { return c.get_time() - 1.0; },
        UnrestrictedUpdate([log](const Context& c, State* next) {
          log->push_back("up x=" + std::to_string(c.get_discrete_state(0)[0]));
          next->get_mutable_discrete_state(0)[0] = 7;
        }));
    DeclareWitnessFunction(
        "seen", WitnessDirection::kCrossesZero, [](const Context& c) { return c.get_time() - 2.0; },
        Publish([log](const Context& c) {
          log->push_back("seen x=" + std::to_string(c.get_discrete_state(0)[0]));
        }));
  }
};

TEST(EventEngine, WitnessEventsRunInPhasesAndOnlyForTheWitnessesThatCrossed) {
  std::vector<std::string> log;
  WitnessBlock block(&log);
  auto context = block.CreateDefaultContext();
  EventEngine engine(block, context.get());
  ASSERT_EQ(engine.num_witnesses(), 2);
  context->SetTime(1.5);
  EXPECT_DOUBLE_EQ(engine.EvaluateWitness(0), 0.5);
  EXPECT_DOUBLE_EQ(engine.EvaluateWitness(1), -0.5);
  const int only_second[2] = {0, 1};
  engine.RunWitnessEvents(only_second);
  const int both[2] = {1, 1};
  engine.RunWitnessEvents(both);  // the publish sees the update's commit
  EXPECT_EQ(log, (std::vector<std::string>{"seen x=0.000000", "up x=0.000000", "seen x=7.000000"}));
  EXPECT_EQ(engine.LeavesWithWitnesses().size(), 1u);
}

/// An unrestricted update that throws after another leaf's update ran in the same phase.
class UnrestrictedThrower final : public LeafSystem {
 public:
  explicit UnrestrictedThrower(bool throws) {
    DeclareAbstractState(0);
    DeclarePeriodicUnrestrictedUpdateEvent(0.001, 0.0, [throws](const Context& c, State* next) {
      next->get_mutable_abstract_state<int>(0) = c.get_abstract_state<int>(0) + 1;
      if (throws && c.get_time() > 0.0015) throw std::runtime_error("boom");
    });
  }
};

TEST(EventEngine, AnExceptionInAnUnrestrictedPhaseLeavesEveryLeafAtItsStateBeforeThePhase) {
  DiagramBuilder builder;
  builder.AddNamedSystem<UnrestrictedThrower>("first", false);
  builder.AddNamedSystem<UnrestrictedThrower>("second", true);
  auto diagram = builder.Build("d");
  auto context = diagram->CreateDefaultContext();
  EventEngine engine(*diagram, context.get());
  for (int k = 0; k < 2; ++k) {
    context->SetTime(0.001 * k);
    engine.RunPeriodicEventsDue();
  }
  context->SetTime(0.002);
  EXPECT_THROW(engine.RunPeriodicEventsDue(), std::runtime_error);
  EXPECT_EQ(context->get_subcontext(0).get_abstract_state<int>(0), 2);
  EXPECT_EQ(context->get_subcontext(1).get_abstract_state<int>(0), 2);
  EXPECT_EQ(engine.DescribeActiveEvent(), "the periodic unrestricted update of 'second' (in 'd')");
  // The discarded phase leaves nothing pending: the next phase commits only its own updates.
  context->SetTime(0.003);
  EXPECT_THROW(engine.RunPeriodicEventsDue(), std::runtime_error);
  EXPECT_EQ(context->get_subcontext(0).get_abstract_state<int>(0), 2);
}

TEST(EventEngine, AnEventWithoutACallbackIsRefusedAtDeclaration) {
  class Empty final : public LeafSystem {
   public:
    Empty() { DeclarePeriodicPublishEvent(0.001, 0.0, PublishCallback{}); }
  };
  try {
    Empty empty;
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("periodic publish event has no callback"),
              std::string::npos)
        << e.what();
  }
}

// Stepping the time by a base tick h, an event of period m·h and offset j·h (j < m) runs exactly
// at the ticks k ≥ j with (k − j) divisible by m, and never skips.
RC_GTEST_PROP(EventEngineProperty, RunsAtEveryDueTickOfAMultiplePeriod, ()) {
  const int m = *rc::gen::inRange(1, 9);
  const int j = *rc::gen::inRange(0, m);
  const int ticks = *rc::gen::inRange(1, 200);
  const double h = 0.001;
  std::vector<std::string> log;
  Recorder recorder(&log, m * h, j * h);
  auto context = recorder.CreateDefaultContext();
  EventEngine engine(recorder, context.get());
  int expected = 0;
  for (int k = 0; k < ticks; ++k) {
    context->SetTime(k * h);
    const int ran = engine.RunPeriodicEventsDue();
    const bool due = k >= j && (k - j) % m == 0;
    RC_ASSERT(ran == (due ? 4 : 0));
    expected += due ? 1 : 0;
  }
  RC_ASSERT(context->get_discrete_state(0)[0] == static_cast<double>(expected));
  RC_ASSERT(engine.statistics().skipped_event_times == 0);
}

/// A guarded periodic update: its abstract state counts the updates that ran; `open` says whether
/// the guard lets it run; a cache entry on xa counts its computations.
class Guarded final : public LeafSystem {
 public:
  explicit Guarded(const bool* open) {
    DeclareAbstractState(0);
    DeclarePeriodicUnrestrictedUpdateEvent(
        0.001, 0.0,
        [](const Context& c, State* next) {
          next->get_mutable_abstract_state<int>(0) = c.get_abstract_state<int>(0) + 1;
        },
        [open](const Context&) { return *open; });
    cache_ = DeclareCacheEntry<int>("doubled", 0,
                                    [this](const Context& c, int* out) {
                                      ++computations;
                                      *out = 2 * c.get_abstract_state<int>(0);
                                    },
                                    {DependencyTicket::xa()});
  }
  int Doubled(const Context& c) const { return EvalCache<int>(c, cache_); }
  mutable int computations = 0;

 private:
  int cache_ = -1;
};

TEST(EventEngine, AGuardThatSaysNothingToDoRunsNothingCopiesNothingAndInvalidatesNothing) {
  bool open = false;
  Guarded system(&open);
  auto context = system.CreateDefaultContext();
  EventEngine engine(system, context.get());
  EXPECT_EQ(system.Doubled(*context), 0);
  EXPECT_EQ(system.computations, 1);
  for (int k = 0; k < 3; ++k) {  // closed: no update, the cache stays valid
    context->SetTime(0.001 * k);
    engine.RunPeriodicEventsDue();
  }
  EXPECT_EQ(context->get_abstract_state<int>(0), 0);
  EXPECT_EQ(engine.statistics().unrestricted_updates, 0);
  EXPECT_EQ(engine.statistics().guarded_skips, 3);
  EXPECT_EQ(system.Doubled(*context), 0);
  EXPECT_EQ(system.computations, 1);
  open = true;  // open: the update runs and its commit invalidates the cache
  context->SetTime(0.003);
  engine.RunPeriodicEventsDue();
  EXPECT_EQ(context->get_abstract_state<int>(0), 1);
  EXPECT_EQ(engine.statistics().unrestricted_updates, 1);
  EXPECT_EQ(engine.statistics().guarded_skips, 3);
  EXPECT_EQ(system.Doubled(*context), 2);
  EXPECT_EQ(system.computations, 2);
}

TEST(EventEngine, AGuardedUpdateWithAnEmptyGuardIsRefusedAtDeclaration) {
  class EmptyGuard final : public LeafSystem {
   public:
    EmptyGuard() {
      set_name("empty_guard");
      DeclarePeriodicUnrestrictedUpdateEvent(
          0.001, 0.0, [](const Context&, State*) {}, EventGuard());
    }
  };
  try {
    EmptyGuard system;
    FAIL() << "an empty guard was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'empty_guard': a guarded periodic update needs a guard"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace dac::systems
