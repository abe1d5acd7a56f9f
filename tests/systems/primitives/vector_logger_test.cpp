#include "dac/systems/primitives/vector_logger.h"

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include "dac/systems/analysis/simulator.h"
#include "dac/systems/framework/diagram_builder.h"
#include "dac/systems/primitives/constant_vector_source.h"
#include "dac/systems/primitives/integrator.h"
#include "dac/systems/primitives/sine.h"

namespace dac::systems {
namespace {

using testing::ContainsRegex;
using testing::ThrowsMessage;

std::string TempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          ("dac_vector_logger_" + std::to_string(getpid()) + "_" + name))
      .string();
}

std::vector<std::string> Split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string field;
  while (std::getline(ss, field, ',')) out.push_back(field);
  return out;
}

TEST(VectorLogger, PeriodicLoggerAt1kHzRecordsEverySampleWithItsExactTime) {
  DiagramBuilder builder;
  auto* sine = builder.AddSystem<Sine>(Eigen::Vector2d(1.0, 0.5), Eigen::Vector2d(6.0, 2.0),
                                       Eigen::Vector2d(0.0, 1.0));
  auto* logger = builder.AddSystem<VectorLogger>(2, 0.001);
  builder.Connect(sine->get_value_output_port(), logger->get_input_port());
  auto diagram = builder.Build();
  Simulator simulator(*diagram);
  simulator.AdvanceTo(1.0);
  const VectorLogger::Log& log = logger->GetLog(simulator.get_context());
  ASSERT_EQ(log.num_samples(), 1001);
  ASSERT_EQ(log.data().rows(), 2);
  ASSERT_EQ(log.data().cols(), 1001);
  for (int k = 0; k < 1001; ++k) {
    const double t = k * 0.001;
    ASSERT_EQ(log.sample_times()[k], t) << "sample " << k;
    ASSERT_EQ(log.data()(0, k), std::sin(6.0 * t)) << "sample " << k;
    ASSERT_EQ(log.data()(1, k), 0.5 * std::sin(2.0 * t + 1.0)) << "sample " << k;
  }
  // A second AdvanceTo continues the same log without repeating t = 1.
  simulator.AdvanceTo(1.002);
  EXPECT_EQ(logger->GetLog(simulator.get_context()).num_samples(), 1003);
}

TEST(VectorLogger, TakeLogMovesTheBuffersOutAndLoggingGoesOn) {
  DiagramBuilder builder;
  auto* sine = builder.AddSystem<Sine>(1.0, 6.0, 0.0, 1);
  auto* logger = builder.AddSystem<VectorLogger>(1, 0.01);
  builder.Connect(sine->get_value_output_port(), logger->get_input_port());
  auto diagram = builder.Build();
  Simulator simulator(*diagram);
  simulator.AdvanceTo(1.0);
  const double* buffer = logger->GetLog(simulator.get_context()).data().data();
  const VectorLogger::Log taken = logger->TakeLog(simulator.get_context());
  ASSERT_EQ(taken.num_samples(), 101);
  EXPECT_EQ(taken.data().data(), buffer);  // the same buffer: moved, not copied
  EXPECT_EQ(taken.data()(0, 100), std::sin(6.0));
  EXPECT_EQ(taken.size(), 1);
  EXPECT_EQ(logger->GetLog(simulator.get_context()).num_samples(), 0);
  simulator.AdvanceTo(1.05);
  const VectorLogger::Log& next = logger->GetLog(simulator.get_context());
  ASSERT_EQ(next.num_samples(), 5);  // 1.01 ... 1.05
  EXPECT_EQ(next.size(), 1);
  EXPECT_EQ(next.sample_times()[0], 101 * 0.01);
}

TEST(VectorLogger, PerStepLoggerRecordsTheInitialStateAndEveryStep) {
  DiagramBuilder builder;
  auto* source = builder.AddSystem<ConstantVectorSource>(Eigen::VectorXd::Constant(1, 2.0));
  auto* integrator = builder.AddSystem<Integrator>(1);
  auto* logger = builder.AddSystem<VectorLogger>(1);
  builder.Connect(source->get_output_port(), integrator->get_input_port());
  builder.Connect(integrator->get_output_port(), logger->get_input_port());
  auto diagram = builder.Build();
  Simulator simulator(*diagram);
  simulator.AdvanceTo(1.5);
  const VectorLogger::Log& log = logger->GetLog(simulator.get_context());
  EXPECT_FALSE(logger->is_periodic());
  EXPECT_EQ(log.num_samples(), simulator.get_statistics().steps + 1);
  EXPECT_EQ(log.sample_times()[0], 0.0);
  EXPECT_EQ(log.sample_times()[log.num_samples() - 1], 1.5);
  for (int k = 0; k < log.num_samples(); ++k) {
    if (k > 0) {
      EXPECT_GT(log.sample_times()[k], log.sample_times()[k - 1]);
    }
    EXPECT_NEAR(log.data()(0, k), 2.0 * log.sample_times()[k], 1e-9);
  }
  logger->ClearLog(simulator.get_context());
  EXPECT_EQ(logger->GetLog(simulator.get_context()).num_samples(), 0);
}

RC_GTEST_PROP(VectorLogger, CsvRoundTripsEverySampleExactly, ()) {
  const int n = *rc::gen::inRange(1, 4);
  const int samples = *rc::gen::inRange(0, 20);
  VectorLogger logger(n, 0.01);
  auto context = logger.CreateDefaultContext();
  VectorLogger::Log expected(n);
  for (int k = 0; k < samples; ++k) {
    Eigen::VectorXd x(n);
    for (int i = 0; i < n; ++i) {
      x[i] =
          *rc::gen::inRange(-1000000, 1000001) / 7.0 * std::pow(10.0, *rc::gen::inRange(-20, 21));
    }
    expected.Append(k * 0.01, x);
  }
  // Feed the samples through the logger's own context: fix the input, set the time, publish.
  for (int k = 0; k < samples; ++k) {
    context->SetTime(expected.sample_times()[k]);
    logger.get_input_port().FixValue(context.get(), Eigen::VectorXd(expected.data().col(k)));
    std::get<PublishCallback>(logger.events().front().callback)(*context);
  }
  std::vector<std::string> names;
  for (int i = 0; i < n; ++i) names.push_back("x" + std::to_string(i));
  const std::string path = TempPath("roundtrip.csv");
  logger.WriteCsv(*context, path, names);
  std::ifstream in(path);
  std::string line;
  RC_ASSERT(static_cast<bool>(std::getline(in, line)));
  std::vector<std::string> header{"time"};
  header.insert(header.end(), names.begin(), names.end());
  RC_ASSERT(Split(line) == header);
  int k = 0;
  while (std::getline(in, line)) {
    const auto fields = Split(line);
    RC_ASSERT(static_cast<int>(fields.size()) == n + 1);
    RC_ASSERT(std::stod(fields[0]) == expected.sample_times()[k]);
    for (int i = 0; i < n; ++i) {
      RC_ASSERT(std::stod(fields[static_cast<size_t>(i + 1)]) == expected.data()(i, k));
    }
    ++k;
  }
  RC_ASSERT(k == samples);
  std::filesystem::remove(path);
}

TEST(VectorLogger, CsvWithDefaultNamesHasAHeaderRow) {
  VectorLogger logger(2, 0.1);
  auto context = logger.CreateDefaultContext();
  const std::string path = TempPath("default.csv");
  logger.WriteCsv(*context, path);
  std::ifstream in(path);
  std::string line;
  ASSERT_TRUE(static_cast<bool>(std::getline(in, line)));
  EXPECT_EQ(line, "time,u0,u1");
  EXPECT_FALSE(static_cast<bool>(std::getline(in, line)));
  std::filesystem::remove(path);
}

TEST(VectorLogger, CsvErrorsNameTheProblem) {
  VectorLogger logger(2, 0.1);
  auto context = logger.CreateDefaultContext();
  EXPECT_THAT([&] { logger.WriteCsv(*context, TempPath("x.csv"), {"a"}); },
              ThrowsMessage<std::invalid_argument>(
                  ContainsRegex("argument 'column_names' has 1 names, but the logged vector has "
                                "size 2")));
  EXPECT_THAT(
      [&] {
        logger.WriteCsv(*context, TempPath("x.csv"), {"a", "b,c"});
      },
      ThrowsMessage<std::invalid_argument>(ContainsRegex("'column_names' entry 1")));
  EXPECT_THAT(
      [&] {
        logger.WriteCsv(*context, "/nonexistent_dac_dir/log.csv", {"a", "b"});
      },
      ThrowsMessage<std::runtime_error>(
          ContainsRegex("cannot open '/nonexistent_dac_dir/log.csv' for writing: No such")));
}

TEST(VectorLogger, RejectsInvalidArgumentsNamingThem) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THAT(
      [] { VectorLogger l(2, 0.0); },
      ThrowsMessage<std::invalid_argument>(ContainsRegex("argument 'publish_period'.*got 0")));
  EXPECT_THAT([] { VectorLogger l(2, -1e-3); },
              ThrowsMessage<std::invalid_argument>(ContainsRegex("argument 'publish_period'")));
  EXPECT_THAT([&] { VectorLogger l(2, nan); },
              ThrowsMessage<std::invalid_argument>(ContainsRegex("argument 'publish_period'")));
  EXPECT_THAT([] { VectorLogger l(2, 0.1, -1.0); },
              ThrowsMessage<std::invalid_argument>(ContainsRegex("argument 'offset'")));
  EXPECT_THAT([] { VectorLogger l(0); },
              ThrowsMessage<std::invalid_argument>(ContainsRegex("VectorLogger: argument 'size'")));
}

}  // namespace
}  // namespace dac::systems
