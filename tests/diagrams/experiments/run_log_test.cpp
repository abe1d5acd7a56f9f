// RunLog: the experiments' CSV table.
#include "dac/diagrams/experiments/run_log.h"

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

namespace dac::experiments {
namespace {

std::filesystem::path TempFile(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / "dac_run_log_test";
  std::filesystem::create_directories(dir);
  return dir / name;
}

TEST(RunLog, RequiredColumnsComeFirstInTheDocumentedOrder) {
  const auto names = RunLogColumns(3);
  const std::vector<std::string> expected = {"t",       "level_set", "clearance", "ee_x",
                                             "ee_y",    "ee_z",      "ee_x_des",  "user_force",
                                             "engaged", "tau_1",     "tau_2",     "tau_3"};
  EXPECT_EQ(names, expected);
}

RC_GTEST_PROP(RunLog, CsvRoundTripIsExact, (std::vector<double> values)) {
  RunLog log({"t", "a", "b"});
  for (std::size_t i = 0; i + 2 < values.size(); i += 3) {
    log.Append({values[i], values[i + 1], std::isinf(values[i + 2]) ? 0.0 : values[i + 2]});
  }
  const auto path = TempFile("round_trip.csv");
  log.WriteCsv(path);
  const RunLog back = RunLog::ReadCsv(path);
  RC_ASSERT(back.names() == log.names());
  RC_ASSERT(back.num_rows() == log.num_rows());
  for (int r = 0; r < log.num_rows(); ++r) {
    for (int c = 0; c < log.num_columns(); ++c) {
      const double x = log.At(r, c), y = back.At(r, c);
      RC_ASSERT((std::isnan(x) && std::isnan(y)) || x == y);
    }
  }
}

TEST(RunLog, ReadCsvNamesTheLineOfABadCell) {
  const auto path = TempFile("bad.csv");
  std::ofstream(path) << "t,a\n0,1\n0.1,x\n";
  try {
    RunLog::ReadCsv(path);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("bad.csv:3"), std::string::npos) << e.what();
  }
  std::ofstream(path) << "t,a\n0,1,2\n";
  EXPECT_THROW(RunLog::ReadCsv(path), std::runtime_error);
}

TEST(RunLog, ColumnAndAppendErrorsNameTheProblem) {
  RunLog log({"t", "a"});
  EXPECT_THROW(log.Append({1.0}), std::invalid_argument);
  try {
    log.Column("b");
    FAIL();
  } catch (const std::out_of_range& e) {
    EXPECT_NE(std::string(e.what()).find("'b'"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("t, a"), std::string::npos);
  }
  EXPECT_THROW(RunLog({"t", "t"}), std::invalid_argument);
  EXPECT_THROW(RunLog({"t", "a,b"}), std::invalid_argument);
}

}  // namespace
}  // namespace dac::experiments
