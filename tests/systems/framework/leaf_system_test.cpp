#include "dac/systems/framework/leaf_system.h"

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>
#include <memory>
#include <stdexcept>
#include <string>

#include "dac/systems/framework/diagram_builder.h"
#include "test_systems.h"

namespace dac::systems {
namespace {

// Two outputs share one declared cache entry; one output also depends on the input.
class Shared final : public LeafSystem {
 public:
  Shared() {
    const int u = DeclareVectorInputPort("u", 1).port().get_index();
    const int square = DeclareCacheEntry<double>("square", 0.0,
                                                 [this](const Context& c, double* out) {
                                                   ++square_calls;
                                                   const double x = get_input_port(0).Eval(c)[0];
                                                   *out = x * x;
                                                 },
                                                 {DependencyTicket::input(u)});
    DeclareVectorOutputPort("a", 1,
                            [square](const Context& c, Eigen::VectorXd* y) {
                              (*y)[0] = EvalCache<double>(c, square) + 1;
                            },
                            {DependencyTicket::cache_entry(square)});
    DeclareVectorOutputPort("b", 1,
                            [square](const Context& c, Eigen::VectorXd* y) {
                              (*y)[0] = EvalCache<double>(c, square) * 2;
                            },
                            {DependencyTicket::cache_entry(square)});
    DeclareVectorOutputPort(
        "state_only", 1, [](const Context& c, Eigen::VectorXd* y) { *y = c.get_discrete_state(0); },
        {DependencyTicket::xd()});
    DeclareDiscreteState(1);
  }
  mutable int square_calls = 0;
};

RC_GTEST_PROP(LeafSystem, SharedCacheEntryIsComputedOncePerInputChange, (double x)) {
  RC_PRE(std::isfinite(x) && std::abs(x) < 1e100);
  Shared system;
  auto context = system.CreateDefaultContext();
  system.get_input_port(0).FixValue(context.get(), Eigen::VectorXd::Constant(1, x));
  RC_ASSERT(system.get_output_port(0).Eval(*context)[0] == x * x + 1);
  RC_ASSERT(system.get_output_port(1).Eval(*context)[0] == x * x * 2);
  RC_ASSERT(system.square_calls == 1);
  system.get_input_port(0).FixValue(context.get(), Eigen::VectorXd::Constant(1, x + 1));
  RC_ASSERT(system.get_output_port(1).Eval(*context)[0] == (x + 1) * (x + 1) * 2);
  RC_ASSERT(system.square_calls == 2);
}

TEST(LeafSystem, FeedthroughFollowsDeclaredPrerequisitesThroughCacheEntries) {
  Shared system;
  EXPECT_TRUE(system.HasDirectFeedthrough(0, 0));
  EXPECT_TRUE(system.HasDirectFeedthrough(0, 1));
  EXPECT_FALSE(system.HasDirectFeedthrough(0, 2));
  test::FirstOrder plant(-1, 1, 0, true);
  EXPECT_FALSE(plant.HasDirectFeedthrough(0, 0));
}

TEST(LeafSystem, UnfixedInputGivesAClearError) {
  test::CountingGain gain(3);
  gain.set_name("gain");
  auto context = gain.CreateDefaultContext();
  try {
    gain.get_output_port(0).Eval(*context);
    FAIL();
  } catch (const std::logic_error& e) {
    EXPECT_STREQ(e.what(),
                 "InputPort::Eval: input 'u' of 'gain' (vector[3]) is not connected and has no "
                 "fixed value");
  }
}

TEST(LeafSystem, FixValueChecksSizeAndType) {
  test::CountingGain gain(3);
  gain.set_name("gain");
  auto context = gain.CreateDefaultContext();
  EXPECT_THROW(gain.get_input_port(0).FixValue(context.get(), Eigen::VectorXd::Zero(2)),
               std::logic_error);
  EXPECT_THROW(gain.get_input_port(0).FixValue(context.get(), std::string("x")), std::logic_error);
}

// A block whose LeafSystem base is not at offset 0 (a data base comes first), with member-function
// calcs for a vector and an abstract output: the converted member pointer must carry the offset.
struct Payload {  // polymorphic, so that it (not LeafSystem) is the primary base at offset 0
  virtual ~Payload() = default;
  double scale = 3.0;
  int padding[5] = {};
};
class OffsetBase final : public Payload, public LeafSystem {
 public:
  OffsetBase() {
    DeclareVectorInputPort("u", 2);
    DeclareAbstractInputPort<std::string>("label", std::string());
    DeclareVectorOutputPort("y", 2, &OffsetBase::CalcY, {DependencyTicket::input(0)});
    DeclareAbstractOutputPort<std::string>("text", std::string(), &OffsetBase::CalcText,
                                           {DependencyTicket::input(1)});
    DeclareVectorOutputPort("from_label", 1, &OffsetBase::CalcFromLabel, {});
  }
  mutable int y_calls = 0;

 private:
  void CalcY(const Context& context, Eigen::VectorXd* y) const {
    ++y_calls;
    *y = scale * EvalVectorInput(context, 0);
  }
  void CalcText(const Context& context, std::string* text) const {
    *text = get_input_port(1).Eval<std::string>(context) + "!";
  }
  // Asks for the abstract input as a vector: a defect in a block, reported by name.
  void CalcFromLabel(const Context& context, Eigen::VectorXd* y) const {
    *y = EvalVectorInput(context, 1).head(1);
  }
};

TEST(LeafSystem, MemberCalcsWorkWhenTheLeafSystemBaseIsNotFirst) {
  OffsetBase block;
  block.set_name("offset");
  ASSERT_NE(static_cast<const void*>(static_cast<const LeafSystem*>(&block)),
            static_cast<const void*>(&block));
  auto context = block.CreateDefaultContext();
  block.get_input_port(0).FixValue(context.get(), Eigen::Vector2d(1.0, -2.0));
  block.get_input_port(1).FixValue(context.get(), std::string("hi"));
  EXPECT_EQ(block.get_output_port(0).Eval(*context), Eigen::Vector2d(3.0, -6.0));
  EXPECT_EQ(block.get_output_port(0).Eval(*context), Eigen::Vector2d(3.0, -6.0));
  EXPECT_EQ(block.y_calls, 1);  // cached
  EXPECT_EQ(block.get_output_port(1).Eval<std::string>(*context), "hi!");
  block.get_input_port(0).FixValue(context.get(), Eigen::Vector2d(0.5, 0.0));
  EXPECT_EQ(block.get_output_port(0).Eval(*context), Eigen::Vector2d(1.5, 0.0));
  EXPECT_EQ(block.y_calls, 2);
}

TEST(LeafSystem, EvalVectorInputOnAnAbstractPortNamesThePortAndTheTypes) {
  OffsetBase block;
  block.set_name("offset");
  auto context = block.CreateDefaultContext();
  block.get_input_port(1).FixValue(context.get(), std::string("hi"));
  try {
    block.get_output_port(2).Eval(*context);
    FAIL() << "a vector was read from an abstract input";
  } catch (const std::logic_error& e) {
    EXPECT_NE(std::string(e.what()).find("input 'label' of 'offset'"), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("Eigen"), std::string::npos) << e.what();
  }
}

TEST(LeafSystem, EvalVectorInputOfAnUnfixedInputGivesTheClearError) {
  OffsetBase block;
  block.set_name("offset");
  auto context = block.CreateDefaultContext();
  try {
    block.get_output_port(0).Eval(*context);
    FAIL();
  } catch (const std::logic_error& e) {
    EXPECT_STREQ(e.what(),
                 "InputPort::Eval: input 'u' of 'offset' (vector[2]) is not connected and has no "
                 "fixed value");
  }
}

class BadEvents final : public LeafSystem {
 public:
  explicit BadEvents(double period) {
    DeclarePeriodicPublishEvent(period, 0.0, [](const Context&) {});
  }
};

TEST(LeafSystem, PeriodicEventsNeedAPositivePeriod) {
  EXPECT_THROW(BadEvents(0.0), std::invalid_argument);
  EXPECT_THROW(BadEvents(-1.0), std::invalid_argument);
  EXPECT_THROW(BadEvents(std::nan("")), std::invalid_argument);
  EXPECT_NO_THROW(BadEvents(0.001));
}

TEST(LeafSystem, DuplicatePortNamesAreRejected) {
  class Dup final : public LeafSystem {
   public:
    Dup() {
      DeclareVectorInputPort("u", 1);
      DeclareVectorInputPort("u", 1);
    }
  };
  EXPECT_THROW(Dup(), std::logic_error);
}

// --- resources
// ------------------------------------------------------------------------------------

/// A stand-in for an OS resource: counts how many are open; "exclusive" refuses a second one, as
/// a fixed UDP port does.
struct Handle {
  static inline int open = 0;
  static inline bool exclusive = false;
  int serial = 0;
  explicit Handle(int s) : serial(s) {
    if (exclusive && open > 0) throw std::runtime_error("address in use: 127.0.0.1:49938");
    ++open;
  }
  ~Handle() { --open; }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
};

class Holder final : public LeafSystem {
 public:
  explicit Holder(bool fails = false) {
    handle_ = DeclareResource<Handle>("handle", [this, fails](const Context&) {
      if (fails) throw std::runtime_error("no such device");
      return std::make_unique<Handle>(++opened);
    });
  }
  Handle& Get(const Context& context) const { return GetResource(context, handle_); }
  mutable int opened = 0;

 private:
  ResourceIndex<Handle> handle_;
};

TEST(LeafSystemResources, AreClosedUntilOpenedAndClosedWithTheContext) {
  Handle::exclusive = false;
  Holder holder;
  holder.set_name("holder");
  {
    auto context = holder.CreateDefaultContext();
    EXPECT_FALSE(holder.IsResourceOpen(*context, 0));
    try {
      holder.Get(*context);
      FAIL() << "expected std::logic_error";
    } catch (const std::logic_error& e) {
      EXPECT_NE(std::string(e.what()).find("'holder': resource 'handle' is not open"),
                std::string::npos)
          << e.what();
    }
    holder.OpenResources(context.get());
    EXPECT_EQ(Handle::open, 1);
    EXPECT_EQ(holder.Get(*context).serial, 1);
    holder.OpenResources(context.get());  // already open: kept
    EXPECT_EQ(holder.opened, 1);
    // A clone starts closed and opens its own.
    auto clone = context->Clone();
    EXPECT_FALSE(holder.IsResourceOpen(*clone, 0));
    holder.OpenResources(clone.get());
    EXPECT_EQ(holder.Get(*clone).serial, 2);
    EXPECT_EQ(Handle::open, 2);
    holder.CloseResources(clone.get());
    EXPECT_EQ(Handle::open, 1);
  }
  EXPECT_EQ(Handle::open, 0);  // destroyed with the context
}

TEST(LeafSystemResources, AnExclusiveResourceRefusesAClonesOpenNamingTheBlock) {
  Handle::exclusive = true;
  Holder holder;
  holder.set_name("robot");
  auto context = holder.CreateDefaultContext();
  holder.OpenResources(context.get());
  auto clone = context->Clone();
  try {
    holder.OpenResources(clone.get());
    FAIL() << "expected ResourceError";
  } catch (const ResourceError& e) {
    EXPECT_NE(std::string(e.what()).find("'robot': could not open resource 'handle': address in "
                                         "use: 127.0.0.1:49938"),
              std::string::npos)
        << e.what();
  }
  context.reset();  // frees it: the clone can open now
  holder.OpenResources(clone.get());
  EXPECT_EQ(Handle::open, 1);
  clone.reset();
  Handle::exclusive = false;
}

TEST(LeafSystemResources, AFailedOpenClosesWhatTheSameCallOpened) {
  Handle::exclusive = false;
  DiagramBuilder builder;
  auto* good = builder.AddNamedSystem<Holder>("good");
  builder.AddNamedSystem<Holder>("bad", true);
  auto diagram = builder.Build("d");
  auto context = diagram->CreateDefaultContext();
  try {
    diagram->OpenResources(context.get());
    FAIL() << "expected ResourceError";
  } catch (const ResourceError& e) {
    EXPECT_NE(std::string(e.what()).find("'bad': could not open resource 'handle': no such device"),
              std::string::npos)
        << e.what();
    EXPECT_THROW(std::rethrow_if_nested(e), std::runtime_error);  // the cause, nested
  }
  EXPECT_EQ(Handle::open, 0);
  EXPECT_FALSE(good->IsResourceOpen(context->get_subcontext(0), 0));
}

}  // namespace
}  // namespace dac::systems
