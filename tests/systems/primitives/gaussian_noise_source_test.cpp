// GaussianNoiseSource: over many ticks of a simulation each entry has mean 0 and standard
// deviation σ (within the sampling error) and the entries are uncorrelated; the output is held
// between ticks and equals Sample(k) from t_k on; equal seeds give equal outputs, other seeds
// others; bad arguments are named.
#include "dac/systems/primitives/gaussian_noise_source.h"

#include <cmath>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include "dac/systems/analysis/simulator.h"
#include "dac/systems/framework/diagram_builder.h"
#include "dac/systems/primitives/vector_logger.h"

namespace dac::systems {
namespace {

using testing::ContainsRegex;
using testing::ThrowsMessage;

// source (period `period`) → logger every `log_period`, for `duration`.
VectorLogger::Log RunNoise(const Eigen::VectorXd& sigma, double period, std::uint64_t seed,
                           double log_period, double duration) {
  DiagramBuilder builder;
  auto* noise = builder.AddSystem<GaussianNoiseSource>(sigma, period, seed);
  auto* logger = builder.AddSystem<VectorLogger>(static_cast<int>(sigma.size()), log_period);
  builder.Connect(noise->get_output_port(), logger->get_input_port());
  auto diagram = builder.Build();
  Simulator simulator(*diagram);
  simulator.AdvanceTo(duration);
  return logger->GetLog(simulator.get_context());
}

TEST(GaussianNoiseSource, MeanAndStandardDeviationOverManyTicks) {
  const Eigen::Vector3d sigma(0.5, 2.0, 0.0);
  const int ticks = 20000;
  const auto log = RunNoise(sigma, 1e-3, 11, 1e-3, (ticks - 1) * 1e-3);
  ASSERT_EQ(log.num_samples(), ticks);
  const Eigen::MatrixXd x = log.data();
  const Eigen::Vector3d mean = x.rowwise().mean();
  const Eigen::MatrixXd centred = x.colwise() - mean;
  const Eigen::Matrix3d cov = centred * centred.transpose() / (ticks - 1);
  for (int i = 0; i < 2; ++i) {
    // 5 standard errors: σ/√N for the mean, σ/√(2N) for the standard deviation.
    EXPECT_NEAR(mean[i], 0.0, 5.0 * sigma[i] / std::sqrt(ticks)) << i;
    EXPECT_NEAR(std::sqrt(cov(i, i)), sigma[i], 5.0 * sigma[i] / std::sqrt(2.0 * ticks)) << i;
  }
  EXPECT_NEAR(cov(0, 1) / (sigma[0] * sigma[1]), 0.0, 5.0 / std::sqrt(ticks));
  EXPECT_TRUE((x.row(2).array() == 0.0).all());  // σ = 0: no noise on that entry
  // Gaussian, not just the right two moments: about 68.3 % within one σ.
  const double within = (x.row(0).array().abs() < sigma[0]).cast<double>().mean();
  EXPECT_NEAR(within, 0.6827, 0.02);
}

TEST(GaussianNoiseSource, HeldBetweenTicksAndEqualToSampleK) {
  const Eigen::Vector2d sigma(1.0, 3.0);
  const double period = 0.01;
  GaussianNoiseSource reference(sigma, period, 99);
  const auto log = RunNoise(sigma, period, 99, 0.001, 0.2);
  for (int j = 0; j < log.num_samples(); ++j) {
    const double t = log.sample_times()[j];
    const auto k = static_cast<std::int64_t>(std::floor(t / period + 1e-9));
    EXPECT_EQ(Eigen::Vector2d(log.data().col(j)), Eigen::Vector2d(reference.Sample(k)))
        << "t = " << t;
  }
}

RC_GTEST_PROP(GaussianNoiseSource, DeterministicPerSeed, ()) {
  const auto seed = *rc::gen::arbitrary<std::uint64_t>();
  const Eigen::Vector2d sigma(1.0, 1.0);
  const auto a = RunNoise(sigma, 0.01, seed, 0.01, 0.1);
  const auto b = RunNoise(sigma, 0.01, seed, 0.01, 0.1);
  const auto c = RunNoise(sigma, 0.01, seed + 1, 0.01, 0.1);
  RC_ASSERT(Eigen::MatrixXd(a.data()) == Eigen::MatrixXd(b.data()));
  RC_ASSERT(Eigen::MatrixXd(a.data()) != Eigen::MatrixXd(c.data()));
}

TEST(GaussianNoiseSource, RejectsBadArgumentsNamingThem) {
  EXPECT_THAT([] { GaussianNoiseSource s(Eigen::Vector2d(1.0, -1.0), 0.1, 0); },
              ThrowsMessage<std::invalid_argument>(ContainsRegex("'sigma'.*negative")));
  EXPECT_THAT([] { GaussianNoiseSource s(Eigen::VectorXd(), 0.1, 0); },
              ThrowsMessage<std::invalid_argument>(ContainsRegex("'sigma.size\\(\\)'")));
  EXPECT_THAT([] { GaussianNoiseSource s(Eigen::Vector2d(1.0, 1.0), 0.0, 0); },
              ThrowsMessage<std::invalid_argument>(ContainsRegex("'period'")));
}

}  // namespace
}  // namespace dac::systems
