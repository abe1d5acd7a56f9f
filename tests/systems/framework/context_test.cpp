#include "dac/systems/framework/context.h"

#include <memory>

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include "dac/systems/framework/diagram_builder.h"
#include "dac/systems/framework/state.h"
#include "test_systems.h"

namespace dac::systems {
namespace {

// A block with one of everything, whose outputs count their computations.
class Everything final : public LeafSystem {
 public:
  Everything() {
    DeclareContinuousState(Eigen::Vector2d(1.0, 2.0));
    DeclareDiscreteState(Eigen::Vector3d(3.0, 4.0, 5.0));
    DeclareAbstractState(std::string("hello"));
    DeclareNumericParameter(Eigen::VectorXd::Constant(1, 0.5));
    DeclareVectorOutputPort("time", 1,
                            [this](const Context& c, Eigen::VectorXd* y) {
                              ++time_calls;
                              (*y)[0] = c.get_time();
                            },
                            {DependencyTicket::time()});
    DeclareVectorOutputPort("xc", 2,
                            [this](const Context& c, Eigen::VectorXd* y) {
                              ++xc_calls;
                              *y = c.get_continuous_state();
                            },
                            {DependencyTicket::xc()});
    DeclareVectorOutputPort("xd_times_p", 3,
                            [this](const Context& c, Eigen::VectorXd* y) {
                              ++xd_calls;
                              *y = c.get_discrete_state(0) * c.get_numeric_parameter(0)[0];
                            },
                            {DependencyTicket::xd(), DependencyTicket::parameters()});
    DeclareAbstractOutputPort<std::string>("text", std::string(),
                                           [this](const Context& c, std::string* y) {
                                             ++xa_calls;
                                             *y = c.get_abstract_state<std::string>(0) + "!";
                                           },
                                           {DependencyTicket::xa()});
  }
  void DoCalcTimeDerivatives(const Context&, Eigen::Ref<Eigen::VectorXd> d) const override {
    d.setZero();
  }
  mutable int time_calls = 0, xc_calls = 0, xd_calls = 0, xa_calls = 0;
};

TEST(Context, HoldsDeclaredDefaults) {
  Everything system;
  auto context = system.CreateDefaultContext();
  EXPECT_EQ(context->get_time(), 0.0);
  EXPECT_EQ(context->get_continuous_state(), Eigen::Vector2d(1, 2));
  EXPECT_EQ(context->get_discrete_state(0), Eigen::Vector3d(3, 4, 5));
  EXPECT_EQ(context->get_abstract_state<std::string>(0), "hello");
  EXPECT_EQ(context->get_numeric_parameter(0)[0], 0.5);
}

TEST(Context, EachChangeInvalidatesExactlyItsDependents) {
  Everything system;
  auto context = system.CreateDefaultContext();
  auto eval_all = [&] {
    for (int i = 0; i < 3; ++i) system.get_output_port(i).Eval(*context);
    system.get_output_port(3).Eval<std::string>(*context);
  };
  eval_all();
  eval_all();
  EXPECT_EQ(system.time_calls, 1);
  EXPECT_EQ(system.xc_calls, 1);
  EXPECT_EQ(system.xd_calls, 1);
  EXPECT_EQ(system.xa_calls, 1);

  context->SetTime(1.0);
  eval_all();
  EXPECT_EQ(system.time_calls, 2);
  EXPECT_EQ(system.xc_calls, 1);

  context->get_mutable_continuous_state()[0] = 7.0;
  eval_all();
  EXPECT_EQ(system.xc_calls, 2);
  EXPECT_EQ(system.xd_calls, 1);

  context->get_mutable_discrete_state(0)[1] = 8.0;
  eval_all();
  EXPECT_EQ(system.xd_calls, 2);
  EXPECT_EQ(system.get_output_port(2).Eval(*context)[1], 4.0);

  context->get_mutable_numeric_parameter(0)[0] = 1.0;
  eval_all();
  EXPECT_EQ(system.xd_calls, 3);
  EXPECT_EQ(system.get_output_port(2).Eval(*context)[1], 8.0);

  context->get_mutable_abstract_state<std::string>(0) = "bye";
  EXPECT_EQ(system.get_output_port(3).Eval<std::string>(*context), "bye!");
  EXPECT_EQ(system.xa_calls, 2);
  EXPECT_EQ(system.time_calls, 2);
}

TEST(Context, SettingTheSameTimeKeepsTheCache) {
  Everything system;
  auto context = system.CreateDefaultContext();
  context->SetTime(2.0);
  system.get_output_port(0).Eval(*context);
  context->SetTime(2.0);
  system.get_output_port(0).Eval(*context);
  EXPECT_EQ(system.time_calls, 1);
}

RC_GTEST_PROP(Context, CloneCopiesStateAndIsIndependent, (double t, double x0, double xd)) {
  RC_PRE(std::isfinite(t) && std::isfinite(x0) && std::isfinite(xd));
  Everything system;
  auto context = system.CreateDefaultContext();
  context->SetTime(t);
  context->get_mutable_continuous_state()[0] = x0;
  context->get_mutable_discrete_state(0)[2] = xd;
  auto copy = context->Clone();
  RC_ASSERT(copy->get_time() == t);
  RC_ASSERT(copy->get_continuous_state()[0] == x0);
  RC_ASSERT(copy->get_discrete_state(0)[2] == xd);
  copy->get_mutable_continuous_state()[0] = x0 + 1.0;
  RC_ASSERT(context->get_continuous_state()[0] == x0);
  RC_ASSERT(system.get_output_port(1).Eval(*copy)[0] == x0 + 1.0);
}

TEST(Context, StateRoundTripsThroughState) {
  Everything system;
  auto context = system.CreateDefaultContext();
  State state;
  context->CopyStateTo(&state);
  state.get_mutable_continuous_state()[1] = -1.0;
  state.get_mutable_discrete_state(0)[0] = -2.0;
  state.get_mutable_abstract_state<std::string>(0) = "changed";
  context->SetStateFrom(state);
  EXPECT_EQ(context->get_continuous_state()[1], -1.0);
  EXPECT_EQ(context->get_discrete_state(0)[0], -2.0);
  EXPECT_EQ(system.get_output_port(3).Eval<std::string>(*context), "changed!");
}

TEST(Context, BadIndicesNameTheSystemAndTheCount) {
  Everything system;
  system.set_name("everything");
  auto context = system.CreateDefaultContext();
  try {
    context->get_discrete_state(3);
    FAIL();
  } catch (const std::out_of_range& e) {
    EXPECT_STREQ(e.what(),
                 "Context of 'everything': discrete state group 3 does not exist (it has 1)");
  }
  EXPECT_THROW(context->get_mutable_abstract_state<int>(0), std::logic_error);
  EXPECT_THROW(context->SetContinuousState(Eigen::VectorXd::Zero(5)), std::invalid_argument);
}

TEST(Context, DiagramContinuousStateIsOneContiguousVector) {
  DiagramBuilder builder;
  builder.AddSystem<test::FirstOrder>(-1.0, 0.0, 1.0, false);
  builder.AddSystem<test::FirstOrder>(-2.0, 0.0, 2.0, false);
  auto diagram = builder.Build();
  auto context = diagram->CreateDefaultContext();
  EXPECT_EQ(context->num_continuous_states(), 2);
  EXPECT_EQ(context->get_continuous_state(), Eigen::Vector2d(1.0, 2.0));
  context->SetContinuousState(Eigen::Vector2d(5.0, 6.0));
  const auto& second = diagram->get_subsystem(1);
  EXPECT_EQ(diagram->GetSubsystemContext(second, *context).get_continuous_state()[0], 6.0);
  EXPECT_EQ(second.GetMyContextFromRoot(*context).continuous_state_offset(), 1);
}

// A selector: y = a or b, by its discrete state (0: a, 1: b); its calc reads only the selected
// input. With on_demand, both inputs are DependencyTicket::input_on_demand; otherwise input().
class Selector final : public LeafSystem {
 public:
  explicit Selector(bool on_demand)
      : a_(DeclareVectorInputPort("a", 1)), b_(DeclareVectorInputPort("b", 1)) {
    DeclareDiscreteState(Eigen::VectorXd::Zero(1));
    const auto ticket =
        on_demand ? &DependencyTicket::input_on_demand
                  : static_cast<DependencyTicket (*)(const InputPort&)>(&DependencyTicket::input);
    DeclareVectorOutputPort("y", 1,
                            [this](const Context& c, Eigen::VectorXd* y) {
                              ++calls;
                              *y = c.get_discrete_state(0)[0] == 0.0 ? a_.Eval(c) : b_.Eval(c);
                            },
                            {ticket(a_), ticket(b_), DependencyTicket::xd()});
  }
  const InputPortOf<Eigen::VectorXd>& a() const { return a_; }
  const InputPortOf<Eigen::VectorXd>& b() const { return b_; }
  mutable int calls = 0;

 private:
  InputPortOf<Eigen::VectorXd> a_;
  InputPortOf<Eigen::VectorXd> b_;
};

TEST(Context, OnDemandTicketsAreInputDependenciesThatTheCalcReads) {
  const Selector selector(true);
  const Prerequisites& pre = selector.cache_entry(0).prerequisites;
  EXPECT_TRUE(pre.DependsOnInput(selector.a().get_index()));
  EXPECT_TRUE(pre.DependsOnInput(selector.b().get_index()));
  EXPECT_TRUE(pre.ReadsInputOnDemand(selector.a().get_index()));
  EXPECT_TRUE(pre.ReadsInputOnDemand(selector.b().get_index()));
  EXPECT_FALSE(Selector(false).cache_entry(0).prerequisites.ReadsInputOnDemand(0));
  // The port overload is the port's own index.
  EXPECT_EQ(DependencyTicket::input(selector.b().port()).index, selector.b().get_index());
  EXPECT_EQ(DependencyTicket::input_on_demand(selector.b()).kind,
            DependencyTicket::Kind::kInputOnDemand);
  // Still feedthrough: an on-demand input can close an algebraic loop.
  EXPECT_TRUE(selector.HasDirectFeedthrough(0, 0));
  EXPECT_TRUE(selector.HasDirectFeedthrough(1, 0));
}

// [u_a → gain a] and [u_b → gain b1 → gain b2] feed the selector's a and b.
struct SelectorLoop {
  std::unique_ptr<Diagram> diagram;
  std::unique_ptr<Context> context;
  const Selector* selector = nullptr;
  const test::CountingGain* a = nullptr;
  const test::CountingGain* b1 = nullptr;
  const test::CountingGain* b2 = nullptr;
  int u_a = -1, u_b = -1, y = -1;

  explicit SelectorLoop(bool on_demand) {
    DiagramBuilder builder;
    a = builder.AddNamedSystem<test::CountingGain>("a", 1, 2.0);
    b1 = builder.AddNamedSystem<test::CountingGain>("b1", 1, 3.0);
    b2 = builder.AddNamedSystem<test::CountingGain>("b2", 1, 5.0);
    selector = builder.AddNamedSystem<Selector>("selector", on_demand);
    u_a = builder.ExportInput(a->get_input_port(0), "u_a");
    u_b = builder.ExportInput(b1->get_input_port(0), "u_b");
    builder.Connect(b1->get_output_port(0), b2->get_input_port(0));
    builder.Connect(a->get_output_port(0), selector->a());
    builder.Connect(b2->get_output_port(0), selector->b());
    y = builder.ExportOutput(selector->get_output_port(0), "y");
    diagram = builder.Build("selection");
    context = diagram->CreateDefaultContext();
    SetA(1.0);
    SetB(1.0);
  }
  void SetA(double u) {
    diagram->get_input_port(u_a).FixValue(context.get(), Eigen::VectorXd::Constant(1, u));
  }
  void SetB(double u) {
    diagram->get_input_port(u_b).FixValue(context.get(), Eigen::VectorXd::Constant(1, u));
  }
  void Select(int which) {
    selector->GetMyMutableContextFromRoot(context.get()).get_mutable_discrete_state(0)[0] = which;
  }
  double Y() { return diagram->get_output_port(y).Eval(*context)[0]; }
  bool YValid() const {
    return selector->GetMyContextFromRoot(*context).is_cache_entry_valid(
        selector->get_output_port(0).cache_index());
  }
};

TEST(Context, AnInputReadOnDemandIsComputedOnlyWhenTheCalcReadsIt) {
  SelectorLoop loop(true);
  EXPECT_EQ(loop.Y(), 2.0);  // a = 2·1
  EXPECT_EQ(loop.a->calls, 1);
  EXPECT_EQ(loop.b1->calls, 0);  // b's chain is not brought up to date before the calc
  EXPECT_EQ(loop.b2->calls, 0);
  // A change on the unread side still invalidates y, and again only a's side is used.
  loop.SetB(2.0);
  EXPECT_FALSE(loop.YValid());
  EXPECT_EQ(loop.Y(), 2.0);
  EXPECT_EQ(loop.selector->calls, 2);
  EXPECT_EQ(loop.a->calls, 1);  // still valid: not recomputed
  EXPECT_EQ(loop.b1->calls + loop.b2->calls, 0);
  // A change on the read side: y follows it.
  loop.SetA(4.0);
  EXPECT_FALSE(loop.YValid());
  EXPECT_EQ(loop.Y(), 8.0);
  EXPECT_EQ(loop.a->calls, 2);
  // Selecting b: its whole chain is computed, in order, with the latest u_b (30 = 5·3·2).
  loop.Select(1);
  EXPECT_FALSE(loop.YValid());
  EXPECT_EQ(loop.Y(), 30.0);
  EXPECT_EQ(loop.b1->calls, 1);
  EXPECT_EQ(loop.b2->calls, 1);
  EXPECT_EQ(loop.a->calls, 2);
  // Now a is the unread side: changing it invalidates y but computes nothing on a's side.
  loop.SetA(5.0);
  EXPECT_FALSE(loop.YValid());
  EXPECT_EQ(loop.Y(), 30.0);
  EXPECT_EQ(loop.a->calls, 2);
  loop.SetB(1.0);
  EXPECT_EQ(loop.Y(), 15.0);
  EXPECT_EQ(loop.b1->calls, 2);
  EXPECT_EQ(loop.b2->calls, 2);
  // Back to a: brought up to date on demand with the u_a set while it was unread.
  loop.Select(0);
  EXPECT_EQ(loop.Y(), 10.0);
  EXPECT_EQ(loop.a->calls, 3);
  EXPECT_EQ(loop.b1->calls + loop.b2->calls, 4);
}

TEST(Context, AnEagerInputIsBroughtUpToDateBeforeTheCalcEvenIfUnread) {
  // The same diagram with input(): every prerequisite is computed before the calc runs.
  SelectorLoop loop(false);
  EXPECT_EQ(loop.Y(), 2.0);
  EXPECT_EQ(loop.a->calls, 1);
  EXPECT_EQ(loop.b1->calls, 1);
  EXPECT_EQ(loop.b2->calls, 1);
  loop.SetB(2.0);
  EXPECT_FALSE(loop.YValid());
  EXPECT_EQ(loop.Y(), 2.0);
  EXPECT_EQ(loop.a->calls, 1);
  EXPECT_EQ(loop.b1->calls, 2);  // computed although the calc reads a
  EXPECT_EQ(loop.b2->calls, 2);
  loop.Select(1);
  EXPECT_EQ(loop.Y(), 30.0);
  EXPECT_EQ(loop.b1->calls, 2);  // already current
}

}  // namespace
}  // namespace dac::systems
