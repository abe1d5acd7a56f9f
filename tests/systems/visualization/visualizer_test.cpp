// Visualizer under the Simulator: frames at 0, p, 2p, …; exact copies of the inputs; the cloud
// written when it changes only; dropped frames counted when nobody consumes; the optional
// clearance input; bad input and options named.
#include "dac/systems/visualization/visualizer.h"

#include <gtest/gtest.h>

#include <vector>

#include "dac/systems/analysis/simulator.h"
#include "visualization_test_support.h"

namespace dac::visualization {
namespace {

using test::MakeVisualizerDiagram;
using test::Ramp;

std::vector<VisualizerFrame> TakeAll(VisualizerChannel* channel) {
  std::vector<VisualizerFrame> frames;
  VisualizerFrame f;
  while (channel->TryTakeFrame(&f)) frames.push_back(f);
  return frames;
}

TEST(Visualizer, PublishesAtMultiplesOfThePeriodWithExactCopies) {
  VisualizerOptions options;
  options.with_clearance_input = true;
  auto d = MakeVisualizerDiagram(3, options, test::BlobField(), 1e9, 0.0);
  systems::Simulator simulator(*d.diagram);
  simulator.AdvanceTo(0.99);
  const std::vector<VisualizerFrame> frames = TakeAll(d.visualizer->channel().get());
  ASSERT_EQ(frames.size(), 30u);  // 0, 1/30, …, 29/30
  for (std::size_t k = 0; k < frames.size(); ++k) {
    const VisualizerFrame& f = frames[k];
    const double t = static_cast<double>(k) * (1.0 / 30.0);
    EXPECT_EQ(f.t, t) << k;
    EXPECT_EQ(f.sequence, k);
    for (int i = 0; i < 3; ++i) {
      EXPECT_EQ(f.q[i], Ramp::Value(0.1, i, t));
      EXPECT_EQ(f.tool[i], Ramp::Value(1.0, i, t));
      EXPECT_EQ(f.force[i], Ramp::Value(2.0, i, t));
    }
    EXPECT_EQ(f.level_set, Ramp::Value(3.0, 0, t));
    EXPECT_EQ(f.engaged, t > 0.5);
    EXPECT_TRUE(f.has_clearance);
    EXPECT_EQ(f.clearance, Ramp::Value(4.0, 0, t));
    EXPECT_EQ(f.cloud_revision, 1u) << "a still cloud is written once";
  }
  EXPECT_EQ(d.visualizer->channel()->dropped_frames(), 0u);
}

TEST(Visualizer, PeriodIsAnOption) {
  VisualizerOptions options;
  options.publish_period = 0.25;
  auto d = MakeVisualizerDiagram(2, options, test::BlobField(), 1e9, 0.0);
  systems::Simulator simulator(*d.diagram);
  simulator.AdvanceTo(1.0);
  const auto frames = TakeAll(d.visualizer->channel().get());
  ASSERT_EQ(frames.size(), 5u);
  for (std::size_t k = 0; k < frames.size(); ++k)
    EXPECT_EQ(frames[k].t, 0.25 * static_cast<double>(k));
  EXPECT_FALSE(frames[0].has_clearance);
}

TEST(Visualizer, CloudIsCopiedWhenItChanges) {
  // The cloud moves by 1 cm every 0.1 s: frames at 0 … 29/30 see 10 clouds.
  const constraints::ImplicitField field = test::BlobField();
  auto d = MakeVisualizerDiagram(2, {}, field, 0.1, 0.01);
  systems::Simulator simulator(*d.diagram);
  simulator.AdvanceTo(0.99);
  VisualizerChannel& channel = *d.visualizer->channel();
  EXPECT_EQ(channel.clouds_written(), 10u);
  const auto frames = TakeAll(&channel);
  ASSERT_EQ(frames.size(), 30u);
  for (const VisualizerFrame& f : frames) {
    EXPECT_EQ(f.cloud_revision, static_cast<std::uint64_t>(std::floor(f.t / 0.1 + 1e-9)) + 1)
        << f.t;
  }
  VisualizerCloud cloud;
  ASSERT_TRUE(channel.ReadCloud(10, &cloud));
  const Eigen::Matrix3Xd expected =
      field.cloud().positions().colwise() + Eigen::Vector3d(0.09, 0.0, 0.0);
  EXPECT_TRUE(cloud.points.isApprox(expected, 1e-15));
  EXPECT_EQ(cloud.original_size, 27u);
}

TEST(Visualizer, ACloudThatChangesAtEveryFrameIsWrittenAtMostOncePerCloudPeriod) {
  // The cloud moves at every 30 Hz frame; written at 0, 8/30, 16/30, 24/30 (the first frames
  // 0.25 s after the last written), and with cloud_period 0 at every frame.
  const constraints::ImplicitField field = test::BlobField();
  auto d = MakeVisualizerDiagram(2, {.cloud_period = 0.25}, field, 1.0 / 30.0, 0.01);
  systems::Simulator simulator(*d.diagram);
  simulator.AdvanceTo(0.99);
  VisualizerChannel& channel = *d.visualizer->channel();
  EXPECT_EQ(channel.clouds_written(), 4u);
  VisualizerCloud cloud;
  ASSERT_TRUE(channel.ReadCloud(4, &cloud));  // the frame-24 cloud, moved 24 steps
  const Eigen::Matrix3Xd expected =
      field.cloud().positions().colwise() + Eigen::Vector3d(0.24, 0.0, 0.0);
  EXPECT_TRUE(cloud.points.isApprox(expected, 1e-14));
  auto every = MakeVisualizerDiagram(2, {.cloud_period = 0.0}, field, 1.0 / 30.0, 0.01);
  systems::Simulator all(*every.diagram);
  all.AdvanceTo(0.99);
  EXPECT_EQ(every.visualizer->channel()->clouds_written(), 30u);
  EXPECT_THROW(Visualizer(2, {.cloud_period = -1.0}), std::invalid_argument);
}

TEST(Visualizer, FramesNobodyConsumesAreCountedAsDropped) {
  VisualizerOptions options;
  options.frame_capacity = 8;
  auto d = MakeVisualizerDiagram(2, options, test::BlobField(), 1e9, 0.0);
  systems::Simulator simulator(*d.diagram);
  simulator.AdvanceTo(0.99);
  VisualizerChannel& channel = *d.visualizer->channel();
  EXPECT_EQ(channel.frames_written(), 30u);
  EXPECT_EQ(channel.dropped_frames(), 22u);
  const auto frames = TakeAll(&channel);
  ASSERT_EQ(frames.size(), 8u);
  EXPECT_EQ(frames.front().sequence, 22u);
  EXPECT_EQ(channel.dropped_frames(), 22u);
}

TEST(Visualizer, PortsAndOptions) {
  Visualizer viz(7);
  EXPECT_EQ(viz.num_input_ports(), 6);
  for (const char* name :
       {"robot_state", "tool_position", "field", "engaged", "user_force", "level_set"}) {
    EXPECT_TRUE(viz.HasInputPort(name)) << name;
  }
  EXPECT_FALSE(viz.HasInputPort("clearance"));
  EXPECT_THROW(viz.get_clearance_input_port(), std::logic_error);
  EXPECT_EQ(viz.channel()->num_joints(), 7);
  EXPECT_THROW(Visualizer(0), std::invalid_argument);
  EXPECT_THROW(Visualizer(2, {.publish_period = 0.0}), std::invalid_argument);
  EXPECT_THROW(Visualizer(2, {.frame_capacity = 1}), std::invalid_argument);
  EXPECT_DOUBLE_EQ(PublishPeriodForTick(1.0 / 30.0, 0.001), 0.033);
  EXPECT_DOUBLE_EQ(PublishPeriodForTick(1e-5, 0.001), 0.001);
  EXPECT_THROW(PublishPeriodForTick(0.1, 0.0), std::invalid_argument);
}

TEST(Visualizer, WrongJointCountIsNamed) {
  // A robot_state of 3 joints into a 2-joint visualizer.
  systems::DiagramBuilder builder;
  auto* state = builder.AddNamedSystem<test::RampState>("state", 3);
  auto* vec3 = builder.AddNamedSystem<Ramp>("v3", 3, 1.0);
  auto* vec1 = builder.AddNamedSystem<Ramp>("v1", 1, 1.0);
  auto* field = builder.AddNamedSystem<test::SteppedField>("field", test::BlobField(), 1.0, 0.0);
  auto* viz = builder.AddNamedSystem<Visualizer>("viz", 2);
  builder.Connect(state->get_output_port(), viz->get_robot_state_input_port());
  builder.Connect(vec3->get_output_port(), viz->get_tool_position_input_port());
  builder.Connect(vec3->get_output_port(), viz->get_user_force_input_port());
  builder.Connect(vec1->get_output_port(), viz->get_level_set_input_port());
  builder.Connect(vec1->get_output_port(), viz->get_engaged_input_port());
  builder.Connect(field->get_output_port(), viz->get_field_input_port());
  auto diagram = builder.Build("wrong");
  systems::Simulator simulator(*diagram);
  try {
    simulator.AdvanceTo(0.1);
    FAIL() << "no exception";
  } catch (const std::exception& e) {
    std::string message = e.what();
    try {
      std::rethrow_if_nested(e);
    } catch (const std::exception& inner) {
      message += std::string(" / ") + inner.what();
    }
    EXPECT_NE(message.find("viz"), std::string::npos) << message;
    EXPECT_NE(message.find("size 3"), std::string::npos) << message;
  }
}

}  // namespace
}  // namespace dac::visualization
