// ComputeSummary: the figures of a run, on synthetic logs whose answers are known.
#include "dac/diagrams/experiments/run_summary.h"

#include <gtest/gtest.h>

#include <cmath>

namespace dac::experiments {
namespace {

RunLog MakeLog(int rows, const std::function<std::vector<double>(double)>& row_at) {
  RunLog log(RunLogColumns(1));
  for (int i = 0; i < rows; ++i) log.Append(row_at(0.01 * i));
  return log;
}

// t, level_set, clearance, ee_x, ee_y, ee_z, ee_x_des, user_force, engaged, tau_1
TEST(RunSummary, DecayingLevelSetGivesSettlingTimeAndNoOvershoot) {
  const double T = 0.3;
  const RunLog log = MakeLog(500, [&](double t) {
    return std::vector<double>{
        t, 0.1 * std::exp(-5.0 * t), 0.02 - 0.01 * t / 5.0, 0.5, 0, 0, 0.5, 0.0, 1.0, 0.0};
  });
  SummaryOptions o{.threshold = T,
                   .has_tracking = true,
                   .has_settling = true,
                   .sim_time_s = 5.0,
                   .wall_time_s = 0.05};
  const auto s = ComputeSummary(log, {}, o);
  // |f| < 0.01 T = 0.003 once 0.1 e^{-5t} < 0.003, t > ln(33.3)/5 = 0.7013
  EXPECT_NEAR(s["settling_time_s"].get<double>(), 0.71, 0.011);
  EXPECT_EQ(s["overshoot_frac"].get<double>(), 0.0);
  EXPECT_EQ(s["tracking_rms_m"].get<double>(), 0.0);
  EXPECT_NEAR(s["min_clearance_m"].get<double>(), 0.02 - 0.01 * 4.99 / 5.0, 1e-12);
  EXPECT_NEAR(s["realtime_factor"].get<double>(), 100.0, 1e-9);
  EXPECT_TRUE(s["engage_times_s"].empty());
}

TEST(RunSummary, OvershootIsTheWorstOppositeExcursionOverTheInitialError) {
  const RunLog log = MakeLog(300, [&](double t) {
    return std::vector<double>{
        t, 0.1 * std::exp(-2 * t) * std::cos(6 * t), 0.01, 0, 0, 0, 0.001, 0, 1, 0};
  });
  const auto s =
      ComputeSummary(log, {}, {.threshold = 0.3, .has_tracking = true, .has_settling = true});
  double worst = 0;
  for (int i = 0; i < 300; ++i) {
    const double t = 0.01 * i;
    worst = std::max(worst, -std::exp(-2 * t) * std::cos(6 * t));
  }
  EXPECT_NEAR(s["overshoot_frac"].get<double>(), worst, 1e-12);
  EXPECT_NEAR(s["tracking_rms_m"].get<double>(), 0.001, 1e-12);
}

TEST(RunSummary, EngagedFiguresUseOnlyEngagedRowsAndSwitchesAreListed) {
  const RunLog log = MakeLog(100, [&](double t) {
    const bool on = t >= 0.2 && t < 0.6;
    return std::vector<double>{t, on ? -0.01 : 0.3, 0.01, 0, 0, 0, 0, 5.0, on ? 1.0 : 0.0, 0};
  });
  const std::vector<ModeSwitchEvent> switches = {{0.195, true, 0.08}, {0.597, false, 0.16}};
  const auto s = ComputeSummary(log, switches, {.threshold = 0.3});
  EXPECT_NEAR(s["level_set_rms_engaged"].get<double>(), 0.01, 1e-12);
  EXPECT_NEAR(s["level_set_min_engaged"].get<double>(), -0.01, 1e-12);
  ASSERT_EQ(s["engage_times_s"].size(), 1u);
  EXPECT_EQ(s["engage_times_s"][0].get<double>(), 0.195);
  EXPECT_EQ(s["disengage_levels"][0].get<double>(), 0.16);
  EXPECT_TRUE(s["tracking_rms_m"].is_null());
  EXPECT_TRUE(s["settling_time_s"].is_null());
  EXPECT_TRUE(s["overshoot_frac"].is_null());
  EXPECT_TRUE(s["realtime_factor"].is_null());  // no wall time given
}

// Two joints and a signed clearance: the tool goes 2 mm through the surface from t = 0.30 to
// t = 0.50 (rows 30..49 inside: 20 rows of 0.01 s).
TEST(RunSummary, SignedClearanceGivesPenetrationAndTimeInsideAndTorqueMaximum) {
  std::vector<std::string> names = RunLogColumns(2);
  names.push_back("signed_clearance");
  RunLog log(names);
  for (int i = 0; i < 100; ++i) {
    const double t = 0.01 * i;
    const double d = (i >= 30 && i < 50) ? -0.002 : 0.004;
    const double tau2 = i == 70 ? -7.5 : 1.0;
    log.Append({t, 0.1, std::fabs(d), 0, 0, 0, 0, 0, 0, 2.0 * std::sin(t), tau2, d});
  }
  const std::vector<ModeSwitchEvent> switches = {
      {0.25, true, 0.08}, {0.55, false, 0.16}, {0.6, true, 0.08}, {0.8, false, 0.16}};
  const auto s = ComputeSummary(log, switches, {.threshold = 0.3});
  EXPECT_TRUE(s["penetration"].get<bool>());
  EXPECT_NEAR(s["time_inside_s"].get<double>(), 0.20, 1e-12);
  EXPECT_EQ(s["min_signed_clearance_m"].get<double>(), -0.002);
  EXPECT_EQ(s["min_clearance_m"].get<double>(), 0.002);
  EXPECT_EQ(s["max_abs_torque_nm"].get<double>(), 7.5);
  EXPECT_EQ(s["first_engage_s"].get<double>(), 0.25);
  EXPECT_EQ(s["last_disengage_s"].get<double>(), 0.8);
}

TEST(RunSummary, NoSignedClearanceColumnOrAllNanGivesNullPenetration) {
  const RunLog plain = MakeLog(
      10, [](double t) { return std::vector<double>{t, 0.1, 0.01, 0, 0, 0, 0, 0, 0, -3.0}; });
  const auto s = ComputeSummary(plain, {}, {});
  EXPECT_TRUE(s["penetration"].is_null());
  EXPECT_TRUE(s["time_inside_s"].is_null());
  EXPECT_TRUE(s["first_engage_s"].is_null());
  EXPECT_TRUE(s["last_disengage_s"].is_null());
  EXPECT_EQ(s["max_abs_torque_nm"].get<double>(), 3.0);

  std::vector<std::string> names = RunLogColumns(1);
  names.push_back("signed_clearance");
  RunLog unknown_normal(names);
  unknown_normal.Append({0.0, 0.1, 0.01, 0, 0, 0, 0, 0, 0, 0, std::nan("")});
  const auto u = ComputeSummary(unknown_normal, {}, {});
  EXPECT_TRUE(u["penetration"].is_null());
  EXPECT_TRUE(u["min_signed_clearance_m"].is_null());
}

TEST(RunSummary, MissingColumnIsNamed) {
  RunLog log({"t", "level_set"});
  try {
    ComputeSummary(log, {}, {});
    FAIL();
  } catch (const std::out_of_range& e) {
    EXPECT_NE(std::string(e.what()).find("clearance"), std::string::npos);
  }
}

}  // namespace
}  // namespace dac::experiments
