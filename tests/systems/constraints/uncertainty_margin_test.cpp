// Properties of UncertaintyMargin: m ≈ k σ for small σ, never above M, monotone in σ; its rates
// and the threshold's are the time derivatives of m and T along a σ path (finite differences);
// T = T₀ − s₀ m; on a real field the zero set moves out by ≈ m; bad options are named.
#include "dac/systems/constraints/uncertainty_margin.h"

#include <cmath>
#include <limits>
#include <stdexcept>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include "test_clouds.h"

namespace dac::constraints {
namespace {

using testing::GenReal;
using testing::ThrowMessage;

UncertaintyMarginOptions Options(double k = 2.0, double max_margin = 5e-4) {
  return {.gain = k,
          .max_margin = max_margin,
          .nominal_threshold = 0.324,
          .gradient_scale = 227.0,
          .min_threshold = 0.162};
}

RC_GTEST_PROP(UncertaintyMargin, IsKSigmaForSmallSigmaBoundedAndMonotone, ()) {
  const UncertaintyMargin margin(Options(GenReal(0.5, 4.0)));
  const double k = margin.options().gain, big_m = margin.options().max_margin;
  const double s1 = GenReal(0.0, 1e-3), s2 = s1 + GenReal(0.0, 1e-3);
  const double m1 = margin.Margin({s1, 0, 0})[0], m2 = margin.Margin({s2, 0, 0})[0];
  RC_ASSERT(m1 >= 0.0 && m2 <= big_m);
  RC_ASSERT(m2 >= m1);
  RC_ASSERT(m1 <= k * s1 + 1e-18);  // tanh x ≤ x
  const double tiny = 1e-7;
  RC_ASSERT(std::abs(margin.Margin({tiny, 0, 0})[0] - k * tiny) <=
            1e-6 * k * tiny);  // x − tanh x ≈ x³/3
  RC_ASSERT(margin.Margin({std::numeric_limits<double>::infinity(), 0, 0})[0] == big_m);
  RC_ASSERT(margin.Margin({std::nan(""), 0, 0})[0] == big_m);
}

RC_GTEST_PROP(UncertaintyMargin, RatesMatchFiniteDifferencesAlongASigmaPath, ()) {
  const UncertaintyMargin margin(Options(GenReal(0.5, 4.0)));
  const double a = GenReal(0.0, 3e-4), b = GenReal(0.0, 2e-4), w = GenReal(1.0, 20.0);
  const auto sigma = [&](double t) {  // σ(t) = a + b (1 + sin ω t) ≥ 0
    return Eigen::Vector3d(a + b * (1.0 + std::sin(w * t)), b * w * std::cos(w * t),
                           -b * w * w * std::sin(w * t));
  };
  const double t = GenReal(0.0, 1.0), h = 1e-5;
  const Eigen::Vector3d m0 = margin.Margin(sigma(t));
  const Eigen::Vector3d mp = margin.Margin(sigma(t + h)), mm = margin.Margin(sigma(t - h));
  RC_ASSERT(std::abs((mp[0] - mm[0]) / (2 * h) - m0[1]) <= 1e-6 * (1e-3 + std::abs(m0[1])));
  RC_ASSERT(std::abs((mp[1] - mm[1]) / (2 * h) - m0[2]) <= 1e-5 * (1e-1 + std::abs(m0[2])));
}

TEST(UncertaintyMargin, ThresholdOutputIsNominalMinusScaledMargin) {
  const UncertaintyMargin margin(Options());
  auto context = margin.CreateDefaultContext();
  margin.get_uncertainty_input_port().FixValue(context.get(), Eigen::Vector3d(1e-4, 1e-3, 0.0));
  const Eigen::VectorXd m = margin.get_margin_output_port().Eval(*context);
  const Eigen::VectorXd t = margin.get_threshold_output_port().Eval(*context);
  EXPECT_DOUBLE_EQ(t[0], 0.324 - 227.0 * m[0]);
  EXPECT_DOUBLE_EQ(t[1], -227.0 * m[1]);
  EXPECT_DOUBLE_EQ(t[2], -227.0 * m[2]);
  EXPECT_GT(m[0], 0.0);
}

TEST(UncertaintyMargin, OnAPatchTheZeroSetMovesOutByTheMargin) {
  // A 16 cm × 16 cm sheet, 4 mm spacing, R = 2 cm, r_min = 1 cm: the LWR phantom's field.
  Eigen::Matrix3Xd p(3, 41 * 41);
  for (int i = 0; i < 41; ++i) {
    for (int j = 0; j < 41; ++j) p.col(41 * i + j) << 0.004 * (i - 20), 0.004 * (j - 20), 0.0;
  }
  ImplicitFieldOptions o;
  o.radius = 0.02;
  o.r_min = 0.01;
  ImplicitField field(PointCloud(p), o);
  const double s0 = UncertaintyMargin::GradientScaleAlong(field, Eigen::Vector3d::Zero(),
                                                          Eigen::Vector3d::UnitZ());
  const auto zero_height = [&](const ImplicitField& f) {
    double lo = 0.0, hi = 0.02;
    while (hi - lo > 1e-10) {
      const double mid = 0.5 * (lo + hi);
      (f.Value(Eigen::Vector3d(0, 0, mid)) < 0.0 ? lo : hi) = mid;
    }
    return lo;
  };
  const double z0 = zero_height(field);
  EXPECT_NEAR(z0, 0.013, 5e-4);  // the sheet's zero set, 13 mm out
  UncertaintyMarginOptions mo = Options(2.0, 5e-4);
  mo.nominal_threshold = field.nominal_threshold();
  mo.gradient_scale = s0;
  const UncertaintyMargin margin(mo);
  const Eigen::Vector3d m = margin.Margin({1e-4, 0, 0});
  field.SetThresholdMotion({.value = mo.nominal_threshold - s0 * m[0]});
  EXPECT_NEAR(zero_height(field) - z0, m[0], 0.1 * m[0]);  // first order in m (measured: 7 %)
}

TEST(UncertaintyMargin, BadOptionsNameTheOption) {
  UncertaintyMarginOptions o = Options();
  o.gain = -1.0;
  EXPECT_THAT(ThrowMessage([&] { UncertaintyMargin m(o); }), ::testing::HasSubstr("options.gain"));
  o = Options();
  o.max_margin = 0.0;
  EXPECT_THAT(ThrowMessage([&] { UncertaintyMargin m(o); }),
              ::testing::HasSubstr("options.max_margin = 0"));
  o = Options(2.0, 1e-3);  // 0.324 − 0.227 = 0.097 < 0.162
  EXPECT_THAT(ThrowMessage([&] { UncertaintyMargin m(o); }),
              ::testing::HasSubstr("not above min_threshold = 0.162"));
  o = Options();
  o.gradient_scale = std::nan("");
  EXPECT_THAT(ThrowMessage([&] { UncertaintyMargin m(o); }),
              ::testing::HasSubstr("options.gradient_scale"));
  ImplicitFieldOptions fo;
  const ImplicitField empty(fo);
  EXPECT_THAT(ThrowMessage([&] {
                UncertaintyMargin::GradientScaleAlong(empty, Eigen::Vector3d::Zero(),
                                                      Eigen::Vector3d::UnitZ());
              }),
              ::testing::HasSubstr("does not cross its zero set"));
}

}  // namespace
}  // namespace dac::constraints
