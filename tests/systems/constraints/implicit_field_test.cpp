#include "dac/systems/constraints/implicit_field.h"

#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <new>
#include <stdexcept>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <Eigen/Geometry>

#include "dac/systems/constraints/brute_force_index.h"
#include "test_clouds.h"

// The replaced operator new/delete below pair malloc with free on purpose; GCC cannot see that
// once it inlines them into this file.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

// Counts heap allocations so that a test can check that queries allocate nothing. This replaces
// the global operator new of this test binary only (instrumentation, not a mock).
namespace {
std::atomic<long> g_allocations{0};
}  // namespace
void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace dac::constraints {
namespace {

using testing::GenRadius;
using testing::GenReal;

struct Scene {
  double R;
  double r_min;
  Eigen::Matrix3Xd p, v, a;
};

// Up to 30 points clustered within 1.5 R of the origin, with velocities and accelerations of
// order R per second (squared).
Scene GenScene(int max_points = 30) {
  Scene s;
  s.R = GenRadius();
  s.r_min = GenReal(0.05, 0.95) * s.R;
  const int n = *rc::gen::inRange(1, max_points + 1);
  s.p.resize(3, n);
  s.v.resize(3, n);
  s.a.resize(3, n);
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < 3; ++k) {
      s.p(k, i) = GenReal(-1.5, 1.5) * s.R;
      s.v(k, i) = GenReal(-1.0, 1.0) * s.R;
      s.a(k, i) = GenReal(-1.0, 1.0) * s.R;
    }
  }
  return s;
}

Eigen::Vector3d GenX(double R, double extent = 2.0) {
  return Eigen::Vector3d(GenReal(-extent, extent) * R, GenReal(-extent, extent) * R,
                         GenReal(-extent, extent) * R);
}

ImplicitFieldOptions Options(double R, double r_min, IndexKind kind = IndexKind::kHashGrid) {
  ImplicitFieldOptions o;
  o.radius = R;
  o.r_min = r_min;
  o.index = kind;
  return o;
}

// The cloud moved along its motion: xᵢ + vᵢ τ + ½ aᵢ τ², velocities vᵢ + aᵢ τ.
ImplicitField Moved(const Scene& s, double tau) {
  Eigen::Matrix3Xd p = s.p + s.v * tau + 0.5 * s.a * tau * tau;
  Eigen::Matrix3Xd v = s.v + s.a * tau;
  return ImplicitField(PointCloud(p, v, s.a), Options(s.R, s.r_min));
}

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected an exception";
  return "";
}

RC_GTEST_PROP(ImplicitField, ValueMatchesEquationTwo, ()) {
  const Scene s = GenScene();
  const ImplicitField field(PointCloud(s.p), Options(s.R, s.r_min));
  const WendlandKernel k(s.R);
  const Eigen::Vector3d x = GenX(s.R);
  double f = k.Threshold(s.r_min);  // eq. (3)
  int count = 0;
  double nearest = std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < s.p.cols(); ++i) {
    const double r = (x - s.p.col(i)).norm();
    f -= k.Value(r);  // eq. (2)
    if (r < s.R) {
      ++count;
      nearest = std::min(nearest, r);
    }
  }
  const FieldSample q = field.Evaluate(x);
  RC_ASSERT(std::abs(q.f - f) <= 1e-12 * (1.0 + std::abs(f)));
  RC_ASSERT(q.neighbours == count);
  RC_ASSERT(std::abs(q.nearest_distance - nearest) <= 1e-12 * s.R || nearest == q.nearest_distance);
  RC_ASSERT(field.Value(x) == q.f || std::abs(field.Value(x) - q.f) <= 1e-13 * (1.0 + std::abs(f)));
  RC_ASSERT(!q.empty);
  RC_ASSERT(!q.has_motion);
  RC_ASSERT(q.df_dt == 0.0 && q.d2f_dt2 == 0.0 && q.dgradient_dt.isZero());
}

RC_GTEST_PROP(ImplicitField, GradientMatchesCentralDifference, ()) {
  const Scene s = GenScene();
  const ImplicitField field(PointCloud(s.p), Options(s.R, s.r_min));
  const Eigen::Vector3d x = GenX(s.R);
  const double h = 1e-5 * s.R;
  const FieldSample q = field.Evaluate(x);
  const double tol = 1e-6 * (1.0 + static_cast<double>(s.p.cols())) / s.R;
  for (int a = 0; a < 3; ++a) {
    const Eigen::Vector3d e = Eigen::Vector3d::Unit(a) * h;
    const double fd = (field.Value(x + e) - field.Value(x - e)) / (2.0 * h);
    RC_ASSERT(std::abs(q.gradient[a] - fd) <= tol);
  }
  double f = 0.0;
  Eigen::Vector3d g;
  field.ValueAndGradient(x, &f, &g);
  RC_ASSERT((g - q.gradient).norm() <= 1e-12 * (1.0 + q.gradient.norm()));
}

RC_GTEST_PROP(ImplicitField, HessianMatchesCentralDifferenceOfGradient, ()) {
  const Scene s = GenScene();
  const ImplicitField field(PointCloud(s.p), Options(s.R, s.r_min));
  const Eigen::Vector3d x = GenX(s.R);
  const double h = 1e-5 * s.R;
  const FieldSample q = field.Evaluate(x);
  const double tol = 1e-6 * (1.0 + static_cast<double>(s.p.cols())) / (s.R * s.R);
  RC_ASSERT((q.hessian - q.hessian.transpose()).norm() <= 1e-12 * (1.0 + q.hessian.norm()));
  for (int a = 0; a < 3; ++a) {
    const Eigen::Vector3d e = Eigen::Vector3d::Unit(a) * h;
    const Eigen::Vector3d fd =
        (field.Evaluate(x + e).gradient - field.Evaluate(x - e).gradient) / (2.0 * h);
    RC_ASSERT((q.hessian.col(a) - fd).cwiseAbs().maxCoeff() <= tol);
  }
}

RC_GTEST_PROP(ImplicitField, TimeDerivativesMatchDifferencesOfTheMovedCloud, ()) {
  const Scene s = GenScene();
  const ImplicitField field(PointCloud(s.p, s.v, s.a), Options(s.R, s.r_min));
  const Eigen::Vector3d x = GenX(s.R);
  const FieldSample q = field.Evaluate(x);
  RC_ASSERT(q.has_motion);
  const double n = 1.0 + static_cast<double>(s.p.cols());

  const double tau = 1e-5;
  const FieldSample plus = Moved(s, tau).Evaluate(x);
  const FieldSample minus = Moved(s, -tau).Evaluate(x);
  // ∂f/∂t and ∂(∇f)/∂t against differences of f and ∇f.
  RC_ASSERT(std::abs(q.df_dt - (plus.f - minus.f) / (2.0 * tau)) <= 1e-6 * n);
  RC_ASSERT(
      ((plus.gradient - minus.gradient) / (2.0 * tau) - q.dgradient_dt).cwiseAbs().maxCoeff() <=
      1e-6 * n / s.R);
  // ∂²f/∂t² against the difference of ∂f/∂t of the moved clouds ...
  RC_ASSERT(std::abs(q.d2f_dt2 - (plus.df_dt - minus.df_dt) / (2.0 * tau)) <= 1e-6 * n);
  // ... and against the second difference of f itself (larger step: rounding ~ ε f / τ²).
  const double tau2 = 1e-3;
  const double f2 =
      (Moved(s, tau2).Evaluate(x).f - 2.0 * q.f + Moved(s, -tau2).Evaluate(x).f) / (tau2 * tau2);
  RC_ASSERT(std::abs(q.d2f_dt2 - f2) <= 2e-3 * n);
}

Eigen::Matrix3d Skew(const Eigen::Vector3d& w) {
  Eigen::Matrix3d s;
  s << 0.0, -w.z(), w.y(), w.z(), 0.0, -w.x(), -w.y(), w.x(), 0.0;
  return s;
}

// A random rigid motion of a body of size ~R: R(t) with ω, α of order 1/s, c of order R.
FrameMotion GenRigidMotion(double R) {
  const Eigen::Vector3d axis = testing::GenUnitVector();
  const Eigen::Vector3d omega = GenX(1.0, 1.0), alpha = GenX(1.0, 1.0);
  FrameMotion m;
  m.rotation = Eigen::AngleAxisd(GenReal(-3.1, 3.1), axis).toRotationMatrix();
  m.translation = GenX(R, 3.0);
  m.rotation_rate = Skew(omega) * m.rotation;  // Ṙ = [ω]× R
  m.rotation_acceleration = (Skew(alpha) + Skew(omega) * Skew(omega)) * m.rotation;  // R̈
  m.translation_rate = GenX(R, 1.0);
  m.translation_acceleration = GenX(R, 1.0);
  m.has_rates = true;
  return m;
}

// The template field with a frame motion is the field of the moved cloud, whose points carry
// the rigid motion's velocities and accelerations (and their own, carried along, if any).
RC_GTEST_PROP(ImplicitField, FrameMotionEqualsTheFieldOfTheMovedCloud, ()) {
  const Scene s = GenScene();
  const bool own_motion = *rc::gen::arbitrary<bool>();
  const FrameMotion m = GenRigidMotion(s.R);
  const Eigen::Matrix3d& rot = m.rotation;
  Eigen::Matrix3Xd x = rot * s.p;
  x.colwise() += m.translation;
  Eigen::Matrix3Xd v = m.rotation_rate * s.p;
  v.colwise() += m.translation_rate;
  Eigen::Matrix3Xd a = m.rotation_acceleration * s.p;
  a.colwise() += m.translation_acceleration;
  if (own_motion) {
    v += rot * s.v;                                // ẋ = Ṙ q + R q̇ + ċ
    a += 2.0 * m.rotation_rate * s.v + rot * s.a;  // ẍ = R̈ q + 2 Ṙ q̇ + R q̈ + c̈
  }
  const ImplicitField world(PointCloud(x, v, a), Options(s.R, s.r_min));
  ImplicitField posed(own_motion ? PointCloud(s.p, s.v, s.a) : PointCloud(s.p),
                      Options(s.R, s.r_min));
  posed.SetFrameMotion(m);
  RC_ASSERT((posed.WorldPositions() - x).cwiseAbs().maxCoeff() <= 1e-12 * s.R * 10);

  // Near the moved cloud, so that neighbours are found.
  const Eigen::Vector3d query =
      x.col(*rc::gen::inRange<Eigen::Index>(0, x.cols())) + GenX(s.R, 1.0);
  const FieldSample w = world.Evaluate(query);
  const FieldSample p = posed.Evaluate(query);
  const double n = 1.0 + static_cast<double>(s.p.cols());
  const double tol = 1e-9 * n;
  RC_ASSERT(p.has_motion);
  RC_ASSERT(std::abs(p.f - w.f) <= tol);
  RC_ASSERT((p.gradient - w.gradient).cwiseAbs().maxCoeff() <= tol / s.R);
  RC_ASSERT((p.hessian - w.hessian).cwiseAbs().maxCoeff() <= tol / (s.R * s.R));
  RC_ASSERT(std::abs(p.df_dt - w.df_dt) <= tol);
  RC_ASSERT((p.dgradient_dt - w.dgradient_dt).cwiseAbs().maxCoeff() <= tol / s.R);
  RC_ASSERT(std::abs(p.d2f_dt2 - w.d2f_dt2) <= tol * 10);
  RC_ASSERT(p.neighbours == w.neighbours);
  if (w.neighbours > 0) RC_ASSERT(std::abs(p.nearest_distance - w.nearest_distance) <= tol * s.R);
  double f = 0.0;
  Eigen::Vector3d g;
  posed.ValueAndGradient(query, &f, &g);
  RC_ASSERT(std::abs(f - w.f) <= tol);
  RC_ASSERT((g - w.gradient).cwiseAbs().maxCoeff() <= tol / s.R);
  RC_ASSERT(std::abs(posed.NearestDistance(query).distance -
                     world.NearestDistance(query).distance) <= tol * s.R);
}

TEST(ImplicitField, FrameMotionRejectsWhatIsNotARigidMotionAndKeepsTheOldOne) {
  ImplicitField field(PointCloud::FromPoints({Eigen::Vector3d(0.0, 0.0, 0.0)}),
                      Options(0.01, 0.005));
  FrameMotion good;
  good.translation = Eigen::Vector3d(1.0, 0.0, 0.0);
  field.SetFrameMotion(good);
  FrameMotion scaled = good;
  scaled.rotation *= 1.01;
  EXPECT_THAT(ErrorOf([&] { field.SetFrameMotion(scaled); }),
              ::testing::HasSubstr("rotation is not a rotation"));
  FrameMotion mirrored = good;
  mirrored.rotation(2, 2) = -1.0;
  EXPECT_THAT(ErrorOf([&] { field.SetFrameMotion(mirrored); }), ::testing::HasSubstr("det R = -1"));
  FrameMotion nan = good;
  nan.translation_rate.x() = std::nan("");
  EXPECT_THAT(ErrorOf([&] { field.SetFrameMotion(nan); }),
              ::testing::HasSubstr("translation_rate is not finite"));
  // The good motion is still in place: the lone point sits at x = 1.
  EXPECT_EQ(field.frame_motion().translation, good.translation);
  EXPECT_NEAR(field.Evaluate(Eigen::Vector3d(1.0, 0.0, 0.0)).nearest_distance, 0.0, 1e-15);
  EXPECT_FALSE(field.Evaluate(Eigen::Vector3d(1.0, 0.0, 0.0)).has_motion);  // no rates given
}

// A moving threshold T(t) = T₀ − a (1 + sin ω t) − b t² (an uncertainty margin's path, T ≤ T₀)
// over a cloud
// moving along its own motion: ∂f/∂t and ∂²f/∂t² of the sample match central differences of f at
// a fixed point, with the field at t ± h built with T(t ± h); ∇f and ∇²f do not see T.
RC_GTEST_PROP(ImplicitField, MovingThresholdEntersTheTimeDerivatives, ()) {
  const Scene s = GenScene();
  const double t0 = ImplicitField(Options(s.R, s.r_min)).nominal_threshold();
  const double a = GenReal(0.0, 0.2) * t0, w = GenReal(0.5, 10.0), b = GenReal(0.0, 0.1) * t0;
  const double t = GenReal(-1.0, 1.0);
  const auto path = [&](double tau) {
    return ThresholdMotion{.value = t0 - a * (1.0 + std::sin(w * tau)) - b * tau * tau,
                           .rate = -a * w * std::cos(w * tau) - 2.0 * b * tau,
                           .acceleration = a * w * w * std::sin(w * tau) - 2.0 * b};
  };
  const auto field_at = [&](double tau) {
    ImplicitField f = Moved(s, tau - t);
    f.SetThresholdMotion(path(tau));
    return f;
  };
  const Eigen::Vector3d x = s.p.col(0) + GenX(s.R, 0.5);
  const ImplicitField now = field_at(t);
  const FieldSample sample = now.Evaluate(x);
  RC_ASSERT(sample.has_motion);
  RC_ASSERT(now.threshold() == path(t).value);
  const ImplicitField nominal = Moved(s, 0.0);
  const FieldSample fixed = nominal.Evaluate(x);
  RC_ASSERT(std::abs(sample.f - (fixed.f - t0 + path(t).value)) <= 1e-12 * (1 + std::abs(fixed.f)));
  RC_ASSERT(sample.gradient == fixed.gradient);
  RC_ASSERT(sample.hessian == fixed.hessian);
  const double h = 1e-4;
  const double fp = field_at(t + h).Value(x), fm = field_at(t - h).Value(x);
  const double fd1 = (fp - fm) / (2 * h);
  const double fd2 = (fp - 2 * sample.f + fm) / (h * h);
  const double n = 1.0 + static_cast<double>(s.p.cols());
  RC_ASSERT(std::abs(fd1 - sample.df_dt) <= 1e-5 * n * (1 + std::abs(sample.df_dt)));
  RC_ASSERT(std::abs(fd2 - sample.d2f_dt2) <= 1e-3 * n * (1 + std::abs(sample.d2f_dt2)));
}

TEST(ImplicitField, ThresholdMotionRejectsBadValuesAndKeepsTheOldOne) {
  ImplicitField field(PointCloud::FromPoints({Eigen::Vector3d(0.0, 0.0, 0.0)}),
                      Options(0.01, 0.005));
  field.SetThresholdMotion({.value = 0.1, .rate = -0.5, .acceleration = 0.0});
  EXPECT_THAT(ErrorOf([&] { field.SetThresholdMotion({.value = 0.0}); }),
              ::testing::HasSubstr("value = 0 must be in (0, psi(0)"));
  EXPECT_THAT(ErrorOf([&] { field.SetThresholdMotion({.value = 3.5}); }),
              ::testing::HasSubstr("value = 3.5"));
  EXPECT_THAT(ErrorOf([&] { field.SetThresholdMotion({.value = 0.1, .rate = std::nan("")}); }),
              ::testing::HasSubstr("rate = nan is not finite"));
  EXPECT_THAT(ErrorOf([&] {
                field.SetThresholdMotion(
                    {.value = 0.1, .acceleration = std::numeric_limits<double>::infinity()});
              }),
              ::testing::HasSubstr("acceleration = inf is not finite"));
  EXPECT_EQ(field.threshold(), 0.1);
  EXPECT_EQ(field.threshold_rate(), -0.5);
  // Far from the point f = T, the moved threshold; ∂f/∂t = Ṫ there too.
  const FieldSample far = field.Evaluate(Eigen::Vector3d(1.0, 0.0, 0.0));
  EXPECT_EQ(far.f, 0.1);
  EXPECT_EQ(far.df_dt, -0.5);
  EXPECT_TRUE(far.has_motion);
  // A rebuild keeps it.
  field.Rebuild(PointCloud::FromPoints({Eigen::Vector3d(0.0, 0.0, 0.001)}));
  EXPECT_EQ(field.threshold(), 0.1);
}

RC_GTEST_PROP(ImplicitField, VelocitiesWithoutAccelerationsMeanZeroAcceleration, ()) {
  Scene s = GenScene();
  const ImplicitField without(PointCloud(s.p, s.v, Eigen::Matrix3Xd()), Options(s.R, s.r_min));
  s.a.setZero();
  const ImplicitField with_zero(PointCloud(s.p, s.v, s.a), Options(s.R, s.r_min));
  const Eigen::Vector3d x = GenX(s.R);
  const FieldSample a = without.Evaluate(x);
  const FieldSample b = with_zero.Evaluate(x);
  RC_ASSERT(a.has_motion);
  RC_ASSERT(a.d2f_dt2 == b.d2f_dt2);
  RC_ASSERT(a.df_dt == b.df_dt);
}

RC_GTEST_PROP(ImplicitField, EveryPointWithinRminOfACloudPointIsForbidden, ()) {
  const Scene s = GenScene();
  const ImplicitField field(PointCloud(s.p), Options(s.R, s.r_min));
  const Eigen::Index i = *rc::gen::inRange<Eigen::Index>(0, s.p.cols());
  const double rho = GenReal(0.0, 1.0) * s.r_min * (1.0 - 1e-9);
  const Eigen::Vector3d x = s.p.col(i) + rho * testing::GenUnitVector();
  RC_ASSERT(field.Value(x) <= 0.0);
}

RC_GTEST_PROP(ImplicitField, LonePointZeroSetIsTheSphereOfRadiusRmin, ()) {
  const double R = GenRadius();
  const double r_min = GenReal(0.05, 0.95) * R;
  const Eigen::Vector3d c = GenX(R, 100.0);
  const ImplicitField field(PointCloud::FromPoints({c}), Options(R, r_min));
  const Eigen::Vector3d u = testing::GenUnitVector();
  RC_ASSERT(std::abs(field.Value(c + r_min * u)) <= 1e-9);
  const double delta = GenReal(1e-4, 0.5);
  RC_ASSERT(field.Value(c + r_min * (1.0 - delta) * u) < 0.0);
  RC_ASSERT(field.Value(c + std::min(r_min * (1.0 + delta), R * (1.0 - 1e-3)) * u) > 0.0);
  // The gradient points outward along u.
  RC_ASSERT(field.Evaluate(c + r_min * u).gradient.normalized().dot(u) > 1.0 - 1e-9);
}

RC_GTEST_PROP(ImplicitField, FieldIsExactlyThresholdWhenNoPointIsWithinR, ()) {
  const Scene s = GenScene();
  const ImplicitField field(PointCloud(s.p), Options(s.R, s.r_min));
  // Either far outside the cluster, or exactly R from the only point of a one-point cloud.
  const Eigen::Vector3d x = s.R * 3.5001 * testing::GenUnitVector() * 2.0;
  const FieldSample q = field.Evaluate(x);
  RC_ASSERT(q.f == field.threshold());
  RC_ASSERT(q.gradient == Eigen::Vector3d::Zero());
  RC_ASSERT(q.hessian == Eigen::Matrix3d::Zero());
  RC_ASSERT(q.neighbours == 0);
  RC_ASSERT(std::isinf(q.nearest_distance));
  const Eigen::Vector3d p0 = s.p.col(0);
  const ImplicitField lone(PointCloud::FromPoints({p0}), Options(s.R, s.r_min));
  Eigen::Vector3d edge = p0;
  edge[*rc::gen::inRange(0, 3)] += *rc::gen::element(-s.R, s.R);
  if ((edge - p0).squaredNorm() >= s.R * s.R) RC_ASSERT(lone.Value(edge) == lone.threshold());
}

RC_GTEST_PROP(ImplicitField, AllIndexKindsAgree, ()) {
  const Scene s = GenScene(80);
  const PointCloud cloud(s.p, s.v, s.a);
  const ImplicitField grid(cloud, Options(s.R, s.r_min, IndexKind::kHashGrid));
  const ImplicitField tree(cloud, Options(s.R, s.r_min, IndexKind::kKdTree));
  const ImplicitField brute(cloud, Options(s.R, s.r_min, IndexKind::kBruteForce));
  for (int k = 0; k < 5; ++k) {
    const Eigen::Vector3d x = GenX(s.R);
    const FieldSample b = brute.Evaluate(x);
    for (const ImplicitField* f : {&grid, &tree}) {
      const FieldSample q = f->Evaluate(x);
      const auto close = [](double u, double w) {
        return std::abs(u - w) <= 1e-12 * (1.0 + std::abs(w));
      };
      RC_ASSERT(close(q.f, b.f));
      RC_ASSERT((q.gradient - b.gradient).norm() <= 1e-12 * (1.0 + b.gradient.norm()));
      RC_ASSERT((q.hessian - b.hessian).norm() <= 1e-12 * (1.0 + b.hessian.norm()));
      RC_ASSERT(close(q.df_dt, b.df_dt));
      RC_ASSERT((q.dgradient_dt - b.dgradient_dt).norm() <= 1e-12 * (1.0 + b.dgradient_dt.norm()));
      RC_ASSERT(close(q.d2f_dt2, b.d2f_dt2));
      RC_ASSERT(q.neighbours == b.neighbours);
      RC_ASSERT(q.nearest_distance == b.nearest_distance);
      RC_ASSERT(f->NearestDistance(x).distance == brute.NearestDistance(x).distance);
    }
  }
}

RC_GTEST_PROP(ImplicitField, BatchEqualsSingleQueries, ()) {
  const Scene s = GenScene();
  const ImplicitField field(PointCloud(s.p, s.v, s.a), Options(s.R, s.r_min));
  const int m = *rc::gen::inRange(0, 20);
  Eigen::Matrix3Xd xs(3, m);
  for (int j = 0; j < m; ++j) xs.col(j) = GenX(s.R);
  std::vector<FieldSample> out(static_cast<std::size_t>(m));
  field.EvaluateBatch(xs, out);
  for (int j = 0; j < m; ++j) {
    const FieldSample q = field.Evaluate(xs.col(j));
    RC_ASSERT(q.f == out[static_cast<std::size_t>(j)].f);
    RC_ASSERT(q.hessian == out[static_cast<std::size_t>(j)].hessian);
    RC_ASSERT(q.d2f_dt2 == out[static_cast<std::size_t>(j)].d2f_dt2);
  }
}

TEST(ImplicitField, BatchRejectsMismatchedSizes) {
  const ImplicitField field(PointCloud::FromPoints({{0, 0, 0}}), Options(1.0, 0.5));
  std::vector<FieldSample> out(2);
  const std::string m = ErrorOf([&] { field.EvaluateBatch(Eigen::Matrix3Xd::Zero(3, 3), out); });
  EXPECT_NE(m.find("3 query points but 2 output samples"), std::string::npos) << m;
}

TEST(ImplicitField, EmptyCloudGivesThresholdAndEmptyFlag) {
  for (IndexKind kind : {IndexKind::kHashGrid, IndexKind::kKdTree, IndexKind::kBruteForce}) {
    const ImplicitField field(PointCloud(), Options(1.0, 0.4, kind));
    const FieldSample q = field.Evaluate(Eigen::Vector3d(0.1, 0.2, 0.3));
    EXPECT_EQ(q.f, field.threshold());
    EXPECT_EQ(q.f, WendlandKernel(1.0).Value(0.4));
    EXPECT_TRUE(q.gradient.isZero());
    EXPECT_TRUE(q.hessian.isZero());
    EXPECT_TRUE(q.empty);
    EXPECT_FALSE(q.has_motion);
    EXPECT_EQ(q.neighbours, 0);
    EXPECT_TRUE(std::isinf(q.nearest_distance));
    EXPECT_TRUE(std::isinf(field.NearestDistance(Eigen::Vector3d::Zero()).distance));
    EXPECT_EQ(field.NearestDistance(Eigen::Vector3d::Zero()).index, NearestPoint::kNone);
  }
}

TEST(ImplicitField, NonFiniteQueryGivesNaN) {
  const ImplicitField field(PointCloud::FromPoints({{0, 0, 0}}), Options(1.0, 0.5));
  const FieldSample q = field.Evaluate(Eigen::Vector3d(std::nan(""), 0.0, 0.0));
  EXPECT_TRUE(std::isnan(q.f));
  EXPECT_TRUE(q.gradient.array().isNaN().all());
  EXPECT_TRUE(std::isnan(q.nearest_distance));
  EXPECT_TRUE(
      std::isnan(field.Value(Eigen::Vector3d(0.0, std::numeric_limits<double>::infinity(), 0.0))));
}

TEST(ImplicitField, RejectsBadRadiusAndRmin) {
  std::string m = ErrorOf([] { ImplicitField(PointCloud(), Options(0.0, 0.5)); });
  EXPECT_NE(m.find("options.radius"), std::string::npos) << m;
  m = ErrorOf([] { ImplicitField(PointCloud(), Options(-1.0, 0.5)); });
  EXPECT_NE(m.find("options.radius = -1"), std::string::npos) << m;
  for (double r_min : {0.0, -0.1, 1.0, 1.5}) {
    m = ErrorOf([&] { ImplicitField(PointCloud(), Options(1.0, r_min)); });
    EXPECT_NE(m.find("options.r_min"), std::string::npos) << m;
  }
}

TEST(ImplicitField, RejectsCloudsAboveTheSizeLimitNamingBothSizes) {
  ImplicitFieldOptions o = Options(1.0, 0.5);
  o.max_points = 10;
  const PointCloud big(Eigen::Matrix3Xd::Zero(3, 11));
  try {
    ImplicitField field(big, o);
    ADD_FAILURE() << "no exception";
  } catch (const std::length_error& e) {
    EXPECT_NE(std::string(e.what()).find("11 points"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("max_points = 10"), std::string::npos) << e.what();
  }
  // Rebuild with too many points leaves the field as it was.
  ImplicitField field(PointCloud(Eigen::Matrix3Xd::Zero(3, 10)), o);
  EXPECT_THROW(field.Rebuild(big), std::length_error);
  EXPECT_EQ(field.cloud().size(), 10u);
  EXPECT_EQ(field.Evaluate(Eigen::Vector3d::Zero()).neighbours, 10);
}

RC_GTEST_PROP(ImplicitField, RebuildEqualsFreshField, ()) {
  const Scene s1 = GenScene();
  const Scene s2 = GenScene();
  ImplicitField field(PointCloud(s1.p), Options(s2.R, s2.r_min));
  field.Rebuild(PointCloud(s2.p, s2.v, s2.a));
  const ImplicitField fresh(PointCloud(s2.p, s2.v, s2.a), Options(s2.R, s2.r_min));
  const Eigen::Vector3d x = GenX(s2.R);
  const FieldSample a = field.Evaluate(x);
  const FieldSample b = fresh.Evaluate(x);
  RC_ASSERT(a.f == b.f);
  RC_ASSERT(a.dgradient_dt == b.dgradient_dt);
}

// With a skin, a Rebuild keeps the index while every point stays within s R of where the index
// last saw it, and the field is still exactly the current cloud's (against a field without a
// skin built on the same cloud); the index is rebuilt exactly when some point moved farther.
RC_GTEST_PROP(ImplicitField, SkinKeepsTheIndexWhileThePointsStayWithinIt, ()) {
  const Scene s = GenScene();
  const IndexKind kind =
      *rc::gen::element(IndexKind::kHashGrid, IndexKind::kKdTree, IndexKind::kBruteForce);
  ImplicitFieldOptions options = Options(s.R, s.r_min, kind);
  options.skin = *rc::gen::element(0.1, 0.25, 1.0);
  ImplicitField field(PointCloud(s.p, s.v, s.a), options);
  Eigen::Matrix3Xd anchors = s.p;
  std::int64_t builds = 1;
  RC_ASSERT(field.num_index_builds() == builds);
  Eigen::Matrix3Xd p = s.p;
  for (int step = 0; step < 6; ++step) {
    // A drift of up to ~0.7 s R per step: some steps stay within the skin, some leave it.
    for (Eigen::Index i = 0; i < p.cols(); ++i) p.col(i) += GenX(0.4 * options.skin * s.R, 1.0);
    const double moved = (p - anchors).colwise().norm().maxCoeff();
    field.Rebuild(PointCloud(p, s.v, s.a));
    if (moved > options.skin * s.R) {
      ++builds;
      anchors = p;
    }
    RC_ASSERT(field.num_index_builds() == builds);
    const ImplicitField exact(PointCloud(p, s.v, s.a), Options(s.R, s.r_min));
    for (int k = 0; k < 4; ++k) {
      const Eigen::Vector3d x =
          p.col(*rc::gen::inRange<Eigen::Index>(0, p.cols())) + GenX(s.R, 1.0);
      const FieldSample a = field.Evaluate(x);
      const FieldSample b = exact.Evaluate(x);
      const double tol = 1e-12 * (1.0 + static_cast<double>(p.cols()));
      RC_ASSERT(a.neighbours == b.neighbours);
      RC_ASSERT(std::abs(a.f - b.f) <= tol);
      RC_ASSERT((a.gradient - b.gradient).cwiseAbs().maxCoeff() <= tol / s.R);
      RC_ASSERT((a.hessian - b.hessian).cwiseAbs().maxCoeff() <= tol / (s.R * s.R));
      RC_ASSERT(std::abs(a.df_dt - b.df_dt) <= tol);
      RC_ASSERT(std::abs(a.d2f_dt2 - b.d2f_dt2) <= tol);
      if (b.neighbours > 0) RC_ASSERT(a.nearest_distance == b.nearest_distance);
      double f = 0.0;
      field.ValueAndGradient(x, &f, nullptr);
      RC_ASSERT(std::abs(f - b.f) <= tol);
      RC_ASSERT(field.NearestDistance(x).distance == exact.NearestDistance(x).distance);
    }
  }
}

// Within the skin NearestDistance asks the stale index for candidates (the anchors within the
// nearest anchor's current distance plus the drift): the same point and distance as a scan of
// the current points, near the cloud (candidates) and far from it (the scan it falls back to).
RC_GTEST_PROP(ImplicitField, NearestWithinTheSkinIsTheScansPoint, ()) {
  const Scene s = GenScene();
  const IndexKind kind =
      *rc::gen::element(IndexKind::kHashGrid, IndexKind::kKdTree, IndexKind::kBruteForce);
  ImplicitFieldOptions options = Options(s.R, s.r_min, kind);
  options.skin = *rc::gen::element(0.1, 0.5, 1.0);
  ImplicitField field(PointCloud(s.p), options);
  Eigen::Matrix3Xd p = s.p;
  for (Eigen::Index i = 0; i < p.cols(); ++i) {
    p.col(i) += GenX(0.5 * options.skin * s.R, 1.0);  // each point within the skin
  }
  field.Rebuild(PointCloud(p));
  RC_ASSERT(field.num_index_builds() == 1);
  for (int k = 0; k < 8; ++k) {
    const double range = *rc::gen::element(0.1, 0.5, 1.0, 4.0) * s.R;
    const Eigen::Vector3d x =
        p.col(*rc::gen::inRange<Eigen::Index>(0, p.cols())) + GenX(range, 1.0);
    const NearestPoint got = field.NearestDistance(x);
    const NearestPoint scan = ScanNearest(p, x);
    RC_ASSERT(got.index == scan.index);
    RC_ASSERT(got.distance == scan.distance);
  }
}

TEST(ImplicitField, RejectsANegativeOrNonFiniteSkin) {
  ImplicitFieldOptions options = Options(0.01, 0.005);
  for (double skin : {-0.1, std::nan("")}) {
    options.skin = skin;
    EXPECT_THAT(ErrorOf([&] { ImplicitField field(options); }),
                ::testing::HasSubstr("options.skin = "));
  }
}

TEST(ImplicitField, RebuildWithinTheSkinAllocatesNothing) {
  Eigen::Matrix3Xd p(3, 500);
  for (int i = 0; i < 500; ++i) p.col(i) << 0.001 * (i % 25), 0.001 * (i / 25), 0.0;
  ImplicitFieldOptions options = Options(0.005, 0.002);
  options.skin = 0.2;
  ImplicitField field(PointCloud(p, p, p), options);
  PointCloud moved(p, p, p);
  const long before = g_allocations.load();
  for (int k = 1; k <= 10; ++k) {
    moved.Refill(500, true, true,
                 [&](Eigen::Matrix3Xd& x, Eigen::Matrix3Xd& v, Eigen::Matrix3Xd& a) {
                   x = p;
                   x.row(2).setConstant(1e-5 * k);  // 0.1 mm at most: within the 1 mm skin
                   v = p;
                   a = p;
                 });
    field.Rebuild(moved);
    (void)field.Evaluate(Eigen::Vector3d(0.01, 0.01, 0.001));
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
  EXPECT_EQ(field.num_index_builds(), 1);
}

TEST(ImplicitField, CopiesAreIndependentSnapshots) {
  for (IndexKind kind : {IndexKind::kHashGrid, IndexKind::kKdTree, IndexKind::kBruteForce}) {
    ImplicitField field(PointCloud::FromPoints({{0, 0, 0}, {0.5, 0, 0}}), Options(1.0, 0.4, kind));
    const ImplicitField copy = field;
    const Eigen::Vector3d x(0.2, 0.1, 0.0);
    const double before = field.Value(x);
    field.Rebuild(PointCloud::FromPoints({{5, 5, 5}}));
    EXPECT_EQ(copy.Value(x), before);
    EXPECT_EQ(field.Value(x), field.threshold());
  }
}

TEST(ImplicitField, QueriesAllocateNothing) {
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < 2000; ++i) {
    pts.emplace_back(0.001 * (i % 50), 0.001 * (i / 50), 0.0005 * std::sin(i));
  }
  const PointCloud cloud = PointCloud::FromPoints(pts);
  Eigen::Matrix3Xd v = Eigen::Matrix3Xd::Ones(3, 2000);
  const PointCloud moving(cloud.positions(), v, v);
  FrameMotion motion;  // a turned and shifted frame: the queries' body-frame path
  motion.rotation = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  motion.translation = Eigen::Vector3d(0.001, -0.002, 0.0);
  motion.rotation_rate = motion.rotation;
  motion.has_rates = true;
  for (IndexKind kind : {IndexKind::kHashGrid, IndexKind::kKdTree, IndexKind::kBruteForce}) {
    for (bool moved : {false, true}) {
      ImplicitField field(moving, Options(0.005, 0.002, kind));
      if (moved) field.SetFrameMotion(motion);
      FieldSample q;
      double f = 0.0;
      Eigen::Vector3d g;
      Eigen::Matrix3Xd xs = Eigen::Matrix3Xd::Constant(3, 4, 0.01);
      std::vector<FieldSample> out(4);
      const long before = g_allocations.load();
      for (int k = 0; k < 100; ++k) {
        const Eigen::Vector3d x(0.0005 * k, 0.01, 0.001);
        field.Evaluate(x, &q);
        field.ValueAndGradient(x, &f, &g);
        field.EvaluateBatch(xs, out);
        (void)field.NearestDistance(x);
      }
      EXPECT_EQ(g_allocations.load() - before, 0)
          << "index kind " << static_cast<int>(kind) << ", frame motion " << moved;
      EXPECT_GT(q.neighbours, 0);
    }
  }
}

}  // namespace
}  // namespace dac::constraints
