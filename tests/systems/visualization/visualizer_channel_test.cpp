// VisualizerChannel: frames in order, overwritten frames counted, the latest frame, clouds by
// revision, truncation, change detection, and a producer and a consumer thread at once.
#include "dac/systems/visualization/visualizer_channel.h"

#include <gtest/gtest.h>

#include <cmath>
#include <thread>

#include "visualization_test_support.h"

namespace dac::visualization {
namespace {

void Write(VisualizerChannel* c, double t) {
  const double q[2] = {t, -t};
  c->WriteFrame(t, q, Eigen::Vector3d(t, 2 * t, 3 * t), Eigen::Vector3d::Constant(-t), t > 5,
                10 * t, false, 0.0);
}

TEST(VisualizerChannel, FramesComeOutInOrderAndExact) {
  VisualizerChannel channel(2, 8, 10);
  for (int k = 0; k < 5; ++k) Write(&channel, 0.1 * k + 1.0 / 3.0);
  VisualizerFrame f;
  for (int k = 0; k < 5; ++k) {
    ASSERT_TRUE(channel.TryTakeFrame(&f));
    const double t = 0.1 * k + 1.0 / 3.0;
    EXPECT_EQ(f.sequence, static_cast<std::uint64_t>(k));
    EXPECT_EQ(f.t, t);
    EXPECT_EQ(f.q, Eigen::Vector2d(t, -t));
    EXPECT_EQ(f.tool, Eigen::Vector3d(t, 2 * t, 3 * t));
    EXPECT_EQ(f.force, Eigen::Vector3d::Constant(-t));
    EXPECT_EQ(f.level_set, 10 * t);
    EXPECT_FALSE(f.has_clearance);
  }
  EXPECT_FALSE(channel.TryTakeFrame(&f));
  EXPECT_EQ(channel.dropped_frames(), 0u);
}

TEST(VisualizerChannel, FramesNobodyTakesAreOverwrittenAndCounted) {
  VisualizerChannel channel(2, 8, 10);
  for (int k = 0; k < 20; ++k) Write(&channel, k);
  EXPECT_EQ(channel.dropped_frames(), 12u);  // before the consumer even looks
  VisualizerFrame latest;
  ASSERT_TRUE(channel.ReadLatestFrame(&latest));
  EXPECT_EQ(latest.t, 19.0);
  VisualizerFrame f;
  for (int k = 12; k < 20; ++k) {
    ASSERT_TRUE(channel.TryTakeFrame(&f));
    EXPECT_EQ(f.t, static_cast<double>(k));
  }
  EXPECT_FALSE(channel.TryTakeFrame(&f));
  EXPECT_EQ(channel.dropped_frames(), 12u);
  EXPECT_EQ(channel.frames_consumed(), 20u);
}

TEST(VisualizerChannel, CloudIsWrittenOnlyWhenItChangesAndTruncatedToCapacity) {
  VisualizerChannel channel(2, 8, 20);
  constraints::ImplicitField field = test::BlobField();  // 27 points
  EXPECT_TRUE(channel.WriteCloudIfChanged(0.0, field));
  EXPECT_FALSE(channel.WriteCloudIfChanged(0.1, field));
  EXPECT_EQ(channel.latest_cloud_revision(), 1u);
  EXPECT_EQ(channel.truncated_clouds(), 1u);
  Write(&channel, 0.1);
  VisualizerFrame f;
  ASSERT_TRUE(channel.TryTakeFrame(&f));
  EXPECT_EQ(f.cloud_revision, 1u);
  VisualizerCloud cloud;
  ASSERT_TRUE(channel.ReadCloud(1, &cloud));
  EXPECT_EQ(cloud.points.cols(), 20);
  EXPECT_EQ(cloud.original_size, 27u);
  EXPECT_EQ(cloud.points, field.cloud().positions().leftCols(20));
  EXPECT_EQ(cloud.field_options.radius, field.radius());

  // Moving the frame moves the world points: a new revision.
  constraints::FrameMotion motion;
  motion.translation = Eigen::Vector3d(0.5, 0, 0);
  field.SetFrameMotion(motion);
  EXPECT_TRUE(channel.WriteCloudIfChanged(0.2, field));
  ASSERT_TRUE(channel.ReadCloud(2, &cloud));
  EXPECT_EQ(cloud.t, 0.2);
  EXPECT_EQ(cloud.points.col(0), field.cloud().positions().col(0) + motion.translation);
  EXPECT_TRUE(channel.ReadCloud(1, &cloud));  // still intact in the other buffer
  // A new cloud of another size (same timestamp) is a change too.
  field.Rebuild(constraints::PointCloud(Eigen::Matrix3Xd::Zero(3, 2)));
  EXPECT_TRUE(channel.WriteCloudIfChanged(0.3, field));
  EXPECT_FALSE(channel.ReadCloud(1, &cloud)) << "revision 1's buffer now holds revision 3";
  ASSERT_TRUE(channel.ReadCloud(3, &cloud));
  EXPECT_EQ(cloud.points.cols(), 2);
}

TEST(VisualizerChannel, BadSizesAreRejected) {
  EXPECT_THROW(VisualizerChannel(-1, 8, 10), std::invalid_argument);
  EXPECT_THROW(VisualizerChannel(2, 1, 10), std::invalid_argument);
}

// A producer thread writing as fast as it can and a consumer taking frames: every frame taken is
// intact (its numbers agree with each other) and in order; taken + dropped = written.
TEST(VisualizerChannel, ConcurrentProducerAndConsumerSeeOnlyWholeFrames) {
  VisualizerChannel channel(2, 16, 10);
  constexpr int kFrames = 200'000;
  std::thread producer([&] {
    for (int k = 0; k < kFrames; ++k) Write(&channel, k);
  });
  std::uint64_t taken = 0;
  double last = -1;
  VisualizerFrame f;
  bool intact = true, ordered = true;
  while (true) {
    const bool done = channel.frames_written() == kFrames;
    while (channel.TryTakeFrame(&f)) {
      ++taken;
      intact = intact && f.q[0] == f.t && f.q[1] == -f.t && f.tool[2] == 3 * f.t &&
               f.level_set == 10 * f.t && f.sequence == static_cast<std::uint64_t>(f.t);
      ordered = ordered && f.t > last;
      last = f.t;
    }
    if (done) break;
  }
  producer.join();
  EXPECT_TRUE(intact);
  EXPECT_TRUE(ordered);
  EXPECT_EQ(taken + channel.dropped_frames(), static_cast<std::uint64_t>(kFrames));
  EXPECT_EQ(last, kFrames - 1.0);
}

}  // namespace
}  // namespace dac::visualization
