#include "dac/systems/constraints/sampled_cloud_sensor.h"

#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include "dac/systems/analysis/simulator.h"
#include "dac/systems/constraints/metaball_field.h"
#include "dac/systems/framework/diagram_builder.h"
#include "dac/systems/framework/leaf_system.h"
#include "test_clouds.h"

namespace dac::constraints {
namespace {

using systems::Context;
using systems::DependencyTicket;
using systems::DiagramBuilder;
using systems::Simulator;

using testing::ThrowMessage;

// Test source (not a mock): n points on a line whose x coordinate is the current time, with
// velocities, so a sample's content tells when it was taken.
class ClockCloud final : public systems::LeafSystem {
 public:
  explicit ClockCloud(int n)
      : n_(n),
        cloud_(DeclareAbstractOutputPort<PointCloud>(
            "cloud", PointCloud(),
            [this](const Context& context, PointCloud* out) {
              const double t = context.get_time();
              out->Refill(n_, true, false,
                          [&](Eigen::Matrix3Xd& p, Eigen::Matrix3Xd& v, Eigen::Matrix3Xd&) {
                            for (int i = 0; i < n_; ++i) p.col(i) << t, 0.001 * i, 0.0;
                            v.setConstant(1.0);
                          });
              out->set_frame("camera");
            },
            {DependencyTicket::time()})) {}
  const systems::OutputPortOf<PointCloud>& get_cloud_output_port() const { return cloud_; }

 private:
  int n_;
  systems::OutputPortOf<PointCloud> cloud_;
};

struct Rig {
  std::unique_ptr<systems::Diagram> diagram;
  SampledCloudSensor* sensor = nullptr;
  MetaballField* field = nullptr;
  std::unique_ptr<Simulator> sim;

  Rig(const SampledCloudSensorOptions& options, int n) {
    DiagramBuilder b;
    auto* source = b.AddNamedSystem<ClockCloud>("truth", n);
    sensor = b.AddNamedSystem<SampledCloudSensor>("sensor", options);
    field = b.AddNamedSystem<MetaballField>("field");
    b.Connect(source->get_cloud_output_port(), sensor->get_cloud_input_port());
    b.Connect(sensor->get_cloud_output_port(), field->get_cloud_input_port());
    diagram = b.Build();
    systems::SimulatorConfig config;
    config.progress_bar = false;
    sim = std::make_unique<Simulator>(*diagram, nullptr, config);
  }
  const Context& ctx() const { return sensor->GetMyContextFromRoot(sim->get_context()); }
  const PointCloud& cloud() const { return sensor->get_cloud_output_port().Eval(ctx()); }
  double age() const { return sensor->get_age_output_port().Eval(ctx())[0]; }
  const SampledCloudSensorState& state() const { return sensor->GetState(ctx()); }
};

TEST(SampledCloudSensor, SamplesExactlyAtFortyHertzAndStripsMotion) {
  Rig rig({}, 3);
  EXPECT_EQ(rig.age(), std::numeric_limits<double>::infinity());
  for (int j = 0; j <= 400; ++j) {
    const double t = j * 0.0025;  // 10 queries per sample period
    rig.sim->AdvanceTo(t);
    const double tk = std::floor(t * 40.0 + 1e-9) / 40.0;  // last sample time
    const PointCloud& c = rig.cloud();
    ASSERT_EQ(c.size(), 3u);
    EXPECT_NEAR(c.timestamp(), tk, 1e-12) << "t = " << t;
    EXPECT_NEAR(c.position(0).x(), c.timestamp(), 1e-12);  // taken at its timestamp
    EXPECT_FALSE(c.has_velocities());
    EXPECT_FALSE(c.has_accelerations());
    EXPECT_EQ(c.frame(), "camera");
    EXPECT_NEAR(rig.age(), t - tk, 1e-12);
    rig.field->get_field_output_port().Eval(
        rig.field->GetMyContextFromRoot(rig.sim->get_context()));  // a consumer at every query
  }
  EXPECT_EQ(rig.state().samples_taken, 41);  // t = 0, 1/40, …, 1
  // The field downstream is rebuilt once per released sample, not per query.
  EXPECT_EQ(rig.field->num_rebuilds(rig.field->GetMyContextFromRoot(rig.sim->get_context())), 41);
}

TEST(SampledCloudSensor, LatencyDelaysEachSample) {
  for (const double latency : {0.03, 0.05, 0.1}) {
    SampledCloudSensorOptions o;
    o.latency = latency;
    Rig rig(o, 1);
    for (int j = 0; j <= 300; ++j) {
      const double t = j * 0.0033;
      rig.sim->AdvanceTo(t);
      // The newest sample t_k with t_k + latency ≤ t.
      const double tk = std::floor((t - latency) * 40.0 + 1e-9) / 40.0;
      if (t < latency - 1e-12) {
        EXPECT_EQ(rig.age(), std::numeric_limits<double>::infinity()) << t;
        EXPECT_TRUE(rig.cloud().empty());
        continue;
      }
      EXPECT_NEAR(rig.cloud().timestamp(), tk, 1e-12) << "latency " << latency << " t = " << t;
      EXPECT_NEAR(rig.cloud().position(0).x(), tk, 1e-12);
      EXPECT_NEAR(rig.age(), t - tk, 1e-12);
      EXPECT_GE(rig.age(), latency - 1e-12);
    }
    EXPECT_LE(rig.state().queue.size(), static_cast<std::size_t>(latency * 40 + 2));
  }
}

TEST(SampledCloudSensor, NoiseHasTheRequestedStandardDeviation) {
  SampledCloudSensorOptions o;
  o.noise_sigma = 1e-3;
  Rig rig(o, 3000);
  rig.sim->AdvanceTo(0.0);
  const PointCloud& c = rig.cloud();
  ASSERT_EQ(c.size(), 3000u);
  double sum = 0, sum2 = 0;
  for (std::size_t i = 0; i < c.size(); ++i) {
    const Eigen::Vector3d e =
        c.position(i) - Eigen::Vector3d(0.0, 0.001 * static_cast<double>(i), 0.0);
    sum += e.sum();
    sum2 += e.squaredNorm();
  }
  const double n = 3.0 * static_cast<double>(c.size());
  const double mean = sum / n;
  const double std = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 0.0, 4.0 * o.noise_sigma / std::sqrt(n));
  EXPECT_NEAR(std, o.noise_sigma, 0.03 * o.noise_sigma);  // ~5 standard errors at n = 9000
}

TEST(SampledCloudSensor, SameSeedGivesIdenticalOutputAndDifferentSeedsDiffer) {
  auto run = [](std::uint64_t seed) {
    SampledCloudSensorOptions o;
    o.noise_sigma = 1e-3;
    o.point_dropout = 0.2;
    o.frame_dropout = 0.2;
    o.seed = seed;
    Rig rig(o, 50);
    std::vector<Eigen::Matrix3Xd> outputs;
    for (int j = 1; j <= 20; ++j) {
      rig.sim->AdvanceTo(j * 0.025);
      outputs.push_back(rig.cloud().positions());
    }
    return outputs;
  };
  const auto a = run(7), b = run(7), c = run(8);
  ASSERT_EQ(a.size(), b.size());
  bool any_difference = false;
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_TRUE(a[k].cols() == b[k].cols() && a[k] == b[k]) << "frame " << k;
    any_difference |= a[k].cols() != c[k].cols() || a[k] != c[k];
  }
  EXPECT_TRUE(any_difference);
}

TEST(SampledCloudSensor, SetSeedReseedsTheContext) {
  SampledCloudSensorOptions o;
  o.noise_sigma = 1e-3;
  o.seed = 1;
  const SampledCloudSensor sensor(o);
  auto c1 = sensor.CreateDefaultContext();
  auto c2 = sensor.CreateDefaultContext();
  EXPECT_EQ(sensor.GetState(*c1).rng, sensor.GetState(*c2).rng);
  sensor.SetSeed(c2.get(), 2);
  EXPECT_NE(sensor.GetState(*c1).rng, sensor.GetState(*c2).rng);
  sensor.SetSeed(c2.get(), 1);
  EXPECT_EQ(sensor.GetState(*c1).rng, sensor.GetState(*c2).rng);
}

TEST(SampledCloudSensor, DropoutFractionsMatchTheProbabilities) {
  SampledCloudSensorOptions o;
  o.point_dropout = 0.3;
  o.frame_dropout = 0.25;
  Rig rig(o, 500);
  long kept = 0, frames = 0;
  double last_stamp = -1;
  for (int j = 0; j <= 400; ++j) {
    rig.sim->AdvanceTo(j * 0.025);
    if (rig.state().has_sample && rig.cloud().timestamp() != last_stamp) {
      last_stamp = rig.cloud().timestamp();
      kept += static_cast<long>(rig.cloud().size());
      ++frames;
    }
  }
  const auto& s = rig.state();
  EXPECT_EQ(s.samples_taken, 401);
  EXPECT_EQ(frames + s.frames_dropped, 401);
  // 401 frames, p = 0.25: standard error 0.022.
  EXPECT_NEAR(static_cast<double>(s.frames_dropped) / 401.0, 0.25, 0.09);
  // ~150000 points, p = 0.3: standard error 0.0012.
  EXPECT_NEAR(1.0 - static_cast<double>(kept) / (500.0 * static_cast<double>(frames)), 0.3, 0.01);
  EXPECT_EQ(static_cast<long>(s.points_dropped) + kept, 500 * frames);
}

TEST(SampledCloudSensor, WholeFrameDropoutKeepsTheOldSampleAndAges) {
  SampledCloudSensorOptions o;
  o.frame_dropout = 1.0;
  Rig rig(o, 2);
  rig.sim->AdvanceTo(1.0);
  EXPECT_TRUE(rig.cloud().empty());
  EXPECT_EQ(rig.age(), std::numeric_limits<double>::infinity());
  EXPECT_EQ(rig.state().frames_dropped, 41);
  // The field of an empty cloud flags it.
  const Context& fctx = rig.field->GetMyContextFromRoot(rig.sim->get_context());
  EXPECT_TRUE(
      rig.field->get_field_output_port().Eval(fctx).Evaluate(Eigen::Vector3d::Zero()).empty);
}

TEST(SampledCloudSensor, BadOptionsNameTheParameterAndValue) {
  auto message = [](auto mutate) {
    SampledCloudSensorOptions o;
    mutate(o);
    return ThrowMessage([&] { SampledCloudSensor s(o); });
  };
  EXPECT_NE(message([](auto& o) { o.rate = 0; }).find("rate = 0"), std::string::npos);
  EXPECT_NE(message([](auto& o) { o.rate = -40; }).find("rate = -40"), std::string::npos);
  EXPECT_NE(message([](auto& o) { o.latency = -0.1; }).find("latency = -0.1"), std::string::npos);
  EXPECT_NE(message([](auto& o) { o.noise_sigma = -1; }).find("noise_sigma = -1"),
            std::string::npos);
  EXPECT_NE(message([](auto& o) { o.point_dropout = 1.5; }).find("point_dropout = 1.5"),
            std::string::npos);
  EXPECT_NE(message([](auto& o) { o.frame_dropout = -0.1; }).find("frame_dropout = -0.1"),
            std::string::npos);
  EXPECT_NE(message([](auto& o) { o.offset = -1; }).find("offset = -1"), std::string::npos);
  EXPECT_NE(message([](auto& o) { o.rate = std::nan(""); }).find("rate"), std::string::npos);
}

}  // namespace
}  // namespace dac::constraints
