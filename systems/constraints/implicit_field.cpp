#include "dac/systems/constraints/implicit_field.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>

#include <Eigen/LU>

namespace dac::constraints {
namespace {

WendlandKernel MakeKernel(const ImplicitFieldOptions& o) {
  systems::CheckOptionFields("ImplicitField", o);  // every range and rule of VisitFields
  try {
    return WendlandKernel(o.radius);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("ImplicitField: options.radius: ") + e.what());
  }
}

double MakeThreshold(const WendlandKernel& k, const ImplicitFieldOptions& o) {
  try {
    return k.Threshold(o.r_min);  // eq. (3)
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("ImplicitField: options.r_min: ") + e.what());
  }
}

void CheckSize(const PointCloud& cloud, const ImplicitFieldOptions& o) {
  if (cloud.size() > o.max_points) {
    std::ostringstream msg;
    msg << "ImplicitField: the cloud has " << cloud.size()
        << " points, more than the configured limit options.max_points = " << o.max_points;
    throw std::length_error(msg.str());
  }
}

void FillNaN(FieldSample* out, bool empty, bool has_motion) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  out->f = nan;
  out->gradient.setConstant(nan);
  out->hessian.setConstant(nan);
  out->df_dt = nan;
  out->dgradient_dt.setConstant(nan);
  out->d2f_dt2 = nan;
  out->neighbours = 0;
  out->nearest_distance = nan;
  out->empty = empty;
  out->has_motion = has_motion;
}

// The sums of eqs. (2) and of the derivatives in the header, over the points within R.
// The index's neighbour (i, d, r²), or — with a skin (`current` non-null: the cloud's positions,
// the index built over older anchors with a larger radius) — point i as it is now, if within R.
// Calls use(i, d, r²) for the points that count.
template <class Use>
auto WithinR(const double* current, const Eigen::Vector3d& x, double radius2, Use&& use) {
  return [current, &x, radius2, &use](std::uint32_t i, const Eigen::Vector3d& d, double r2) {
    if (current == nullptr) {
      use(i, d, r2);
      return;
    }
    const double* p = current + 3 * static_cast<std::size_t>(i);
    const Eigen::Vector3d dc(x[0] - p[0], x[1] - p[1], x[2] - p[2]);
    const double rc2 = SquaredDistance(dc[0], dc[1], dc[2]);
    if (rc2 < radius2) use(i, dc, rc2);
  };
}

template <class IndexT>
void Accumulate(const IndexT& index, const PointCloud& cloud, const double* current,
                const WendlandKernel& kernel, double threshold, const Eigen::Vector3d& x,
                FieldSample* out) {
  double sum_psi = 0.0;
  Eigen::Vector3d sum_gd = Eigen::Vector3d::Zero();
  Eigen::Matrix3d sum_hdd = Eigen::Matrix3d::Zero();
  double sum_g = 0.0;
  double df_dt = 0.0;
  Eigen::Vector3d dgrad_dt = Eigen::Vector3d::Zero();
  double d2f_dt2 = 0.0;
  double min_r2 = std::numeric_limits<double>::infinity();
  int count = 0;
  const bool has_v = cloud.has_velocities() && !cloud.empty();
  const bool has_a = cloud.has_accelerations() && !cloud.empty();
  const double* vel = has_v ? cloud.velocities().data() : nullptr;
  const double* acc = has_a ? cloud.accelerations().data() : nullptr;
  const double radius2 = kernel.radius() * kernel.radius();
  auto use = [&](std::uint32_t i, const Eigen::Vector3d& d, double r2) {
    const WendlandTerms t = kernel.Terms(std::sqrt(r2));
    ++count;
    if (r2 < min_r2) min_r2 = r2;
    sum_psi += t.value;
    sum_g += t.d1_over_r;
    sum_gd += t.d1_over_r * d;
    sum_hdd.noalias() += (t.g_prime_over_r * d) * d.transpose();
    if (has_v) {
      const Eigen::Map<const Eigen::Vector3d> v(vel + 3 * static_cast<std::size_t>(i));
      const double dv = d.dot(v);
      df_dt += t.d1_over_r * dv;
      dgrad_dt += (t.g_prime_over_r * dv) * d + t.d1_over_r * v;
      double da = 0.0;
      if (has_a)
        da = d.dot(Eigen::Map<const Eigen::Vector3d>(acc + 3 * static_cast<std::size_t>(i)));
      d2f_dt2 += t.d1_over_r * (da - v.squaredNorm()) - t.g_prime_over_r * dv * dv;
    }
  };
  index.ForEachWithin(x, WithinR(current, x, radius2, use));
  out->f = threshold - sum_psi;  // eq. (2)
  out->gradient = -sum_gd;
  out->hessian = -sum_hdd;
  out->hessian.diagonal().array() -= sum_g;
  out->df_dt = df_dt;
  out->dgradient_dt = dgrad_dt;
  out->d2f_dt2 = d2f_dt2;
  out->neighbours = count;
  out->nearest_distance = std::sqrt(min_r2);
  out->empty = cloud.empty();
  out->has_motion = cloud.has_velocities();
}

template <class IndexT>
void AccumulateValueAndGradient(const IndexT& index, const double* current,
                                const WendlandKernel& kernel, double threshold,
                                const Eigen::Vector3d& x, double* f, Eigen::Vector3d* gradient) {
  double sum_psi = 0.0;
  Eigen::Vector3d sum_gd = Eigen::Vector3d::Zero();
  // The value alone (gradient == nullptr) skips the kernel's derivative; f is the same sum.
  auto accumulate = [&](auto with_gradient) {
    auto use = [&](std::uint32_t, [[maybe_unused]] const Eigen::Vector3d& d, double r2) {
      const double r = std::sqrt(r2);
      sum_psi += kernel.Value(r);
      if constexpr (decltype(with_gradient)::value) sum_gd += kernel.FirstDerivativeOverR(r) * d;
    };
    index.ForEachWithin(x, WithinR(current, x, kernel.radius() * kernel.radius(), use));
  };
  if (gradient != nullptr) {
    accumulate(std::true_type{});
  } else {
    accumulate(std::false_type{});
  }
  *f = threshold - sum_psi;  // eq. (2)
  if (gradient != nullptr) *gradient = -sum_gd;
}

}  // namespace

ImplicitField::ImplicitField(PointCloud cloud, const ImplicitFieldOptions& options)
    : options_(options),
      kernel_(MakeKernel(options)),
      nominal_threshold_(MakeThreshold(kernel_, options)),
      threshold_(nominal_threshold_) {
  switch (options.index) {
    case IndexKind::kHashGrid:
      index_.emplace<SpatialHashGrid>();
      break;
    case IndexKind::kKdTree:
      index_.emplace<KdTreeIndex>();
      break;
    case IndexKind::kBruteForce:
      index_.emplace<BruteForceIndex>();
      break;
    default: {
      std::ostringstream msg;
      msg << "ImplicitField: options.index = " << static_cast<int>(options.index)
          << " is not an IndexKind";
      throw std::invalid_argument(msg.str());
    }
  }
  Rebuild(std::move(cloud));
}

ImplicitField::ImplicitField(const ImplicitFieldOptions& options)
    : ImplicitField(PointCloud(), options) {}

void ImplicitField::Rebuild(const PointCloud& cloud) {
  CheckSize(cloud, options_);
  if (!StillWithinSkin(cloud.positions())) BuildIndex(cloud.positions());
  cloud_ = cloud;
}

void ImplicitField::Rebuild(PointCloud&& cloud) {
  CheckSize(cloud, options_);
  if (!StillWithinSkin(cloud.positions())) BuildIndex(cloud.positions());
  cloud_ = std::move(cloud);
}

bool ImplicitField::StillWithinSkin(const Eigen::Matrix3Xd& positions) {
  if (!(options_.skin > 0.0) || index_builds_ == 0 || positions.cols() != anchors_.cols()) {
    return false;
  }
  // Every point within s R of its anchor: a point within R of x now is within R (1 + s) of x
  // as an anchor, so the index still finds it.
  const double limit = options_.skin * kernel_.radius();
  const double limit2 = limit * limit;
  double max2 = 0.0;
  for (Eigen::Index i = 0; i < positions.cols(); ++i) {
    const double d2 = (positions.col(i) - anchors_.col(i)).squaredNorm();
    if (d2 > limit2) return false;
    max2 = std::max(max2, d2);
  }
  anchored_exactly_ = max2 == 0.0;
  anchor_drift_ = std::sqrt(max2);
  return true;
}

void ImplicitField::BuildIndex(const Eigen::Matrix3Xd& positions) {
  const double radius = kernel_.radius() * (1.0 + options_.skin);
  std::visit([&](auto& index) { index.Build(positions, radius); }, index_);
  if (options_.skin > 0.0) anchors_ = positions;
  anchored_exactly_ = true;
  anchor_drift_ = 0.0;
  ++index_builds_;
}

void ImplicitField::SetFrameMotion(const FrameMotion& motion) {
  const auto check_finite = [](const auto& m, const char* name) {
    if (!m.allFinite()) {
      std::ostringstream msg;
      msg << "ImplicitField::SetFrameMotion: " << name << " is not finite:\n" << m;
      throw std::invalid_argument(msg.str());
    }
  };
  check_finite(motion.rotation, "rotation");
  check_finite(motion.translation, "translation");
  check_finite(motion.rotation_rate, "rotation_rate");
  check_finite(motion.translation_rate, "translation_rate");
  check_finite(motion.rotation_acceleration, "rotation_acceleration");
  check_finite(motion.translation_acceleration, "translation_acceleration");
  const double orthogonality =
      (motion.rotation.transpose() * motion.rotation - Eigen::Matrix3d::Identity())
          .cwiseAbs()
          .maxCoeff();
  if (!(orthogonality <= 1e-9) || !(motion.rotation.determinant() > 0.0)) {
    std::ostringstream msg;
    msg << "ImplicitField::SetFrameMotion: rotation is not a rotation (max |R^T R - I| = "
        << orthogonality << ", det R = " << motion.rotation.determinant() << "):\n"
        << motion.rotation;
    throw std::invalid_argument(msg.str());
  }
  motion_ = motion;
  moved_ =
      !(motion.rotation == Eigen::Matrix3d::Identity() && motion.translation.isZero(0.0) &&
        motion.rotation_rate.isZero(0.0) && motion.translation_rate.isZero(0.0) &&
        motion.rotation_acceleration.isZero(0.0) && motion.translation_acceleration.isZero(0.0));
}

void ImplicitField::SetThresholdMotion(const ThresholdMotion& t) {
  const auto bad = [](const char* member, double value, const char* why) {
    std::ostringstream msg;
    msg << "ImplicitField::SetThresholdMotion: " << member << " = " << value << " " << why;
    throw std::invalid_argument(msg.str());
  };
  const double top = kernel_.Value(0.0);  // ψ(0): a larger T would make f > 0 nowhere
  if (!std::isfinite(t.value) || !(t.value > 0.0) || t.value > top) {
    bad("value", t.value, ("must be in (0, psi(0) = " + std::to_string(top) + "]").c_str());
  }
  if (!std::isfinite(t.rate)) bad("rate", t.rate, "is not finite");
  if (!std::isfinite(t.acceleration)) bad("acceleration", t.acceleration, "is not finite");
  threshold_ = t.value;
  threshold_rate_ = t.rate;
  threshold_acceleration_ = t.acceleration;
}

Eigen::Matrix3Xd ImplicitField::WorldPositions() const {
  Eigen::Matrix3Xd world = motion_.rotation * cloud_.positions();
  world.colwise() += motion_.translation;
  return world;
}

void ImplicitField::Evaluate(const Eigen::Vector3d& x, FieldSample* out) const {
  if (!x.allFinite()) {
    FillNaN(out, cloud_.empty(), cloud_.has_velocities() || motion_.has_rates);
    return;
  }
  std::visit(
      [&](const auto& index) {
        Accumulate(index, cloud_, current_positions(), kernel_, threshold_, ToBody(x), out);
      },
      index_);
  out->has_motion = out->has_motion || motion_.has_rates;
  if (threshold_rate_ != 0.0 || threshold_acceleration_ != 0.0) {
    out->df_dt += threshold_rate_;            // ∂f/∂t of T(t) − Σ ψ
    out->d2f_dt2 += threshold_acceleration_;  // ∂²f/∂t²
    out->has_motion = true;
  }
  if (!moved_) return;
  // The body-frame sample at y = Rᵀ (x − c), into the world (header comment).
  const Eigen::Matrix3d& rot = motion_.rotation;
  const Eigen::Vector3d r = x - motion_.translation;
  const Eigen::Vector3d grad_b = out->gradient;
  const Eigen::Matrix3d hess_b = out->hessian;
  const Eigen::Vector3d ydot =
      motion_.rotation_rate.transpose() * r - rot.transpose() * motion_.translation_rate;
  const Eigen::Vector3d yddot = motion_.rotation_acceleration.transpose() * r -
                                2.0 * motion_.rotation_rate.transpose() * motion_.translation_rate -
                                rot.transpose() * motion_.translation_acceleration;
  const Eigen::Vector3d hess_ydot = hess_b * ydot;
  // ∂²f/∂t² = ẏᵀ ∇²f_b ẏ + 2 ∂(∇f_b)/∂t·ẏ + ∇f_b·ÿ + ∂²f_b/∂t²
  out->d2f_dt2 += ydot.dot(hess_ydot) + 2.0 * out->dgradient_dt.dot(ydot) + grad_b.dot(yddot);
  out->df_dt += grad_b.dot(ydot);  // ∂f/∂t = ∇f_b·ẏ + ∂f_b/∂t
  // ∂(∇f)/∂t = Ṙ ∇f_b + R (∇²f_b ẏ + ∂(∇f_b)/∂t)
  out->dgradient_dt = motion_.rotation_rate * grad_b + rot * (hess_ydot + out->dgradient_dt);
  out->gradient = rot * grad_b;                   // ∇f = R ∇f_b
  out->hessian = rot * hess_b * rot.transpose();  // ∇²f = R ∇²f_b Rᵀ
}

void ImplicitField::ValueAndGradient(const Eigen::Vector3d& x, double* f,
                                     Eigen::Vector3d* gradient) const {
  if (!x.allFinite()) {
    *f = std::numeric_limits<double>::quiet_NaN();
    if (gradient != nullptr) gradient->setConstant(*f);
    return;
  }
  const Eigen::Vector3d y = ToBody(x);
  std::visit(
      [&](const auto& index) {
        AccumulateValueAndGradient(index, current_positions(), kernel_, threshold_, y, f, gradient);
      },
      index_);
  if (moved_ && gradient != nullptr) *gradient = motion_.rotation * *gradient;
}

double ImplicitField::Value(const Eigen::Vector3d& x) const {
  double f = 0.0;
  ValueAndGradient(x, &f, nullptr);
  return f;
}

void ImplicitField::EvaluateBatch(const Eigen::Ref<const Eigen::Matrix3Xd>& xs,
                                  std::span<FieldSample> out) const {
  if (out.size() != static_cast<std::size_t>(xs.cols())) {
    std::ostringstream msg;
    msg << "ImplicitField::EvaluateBatch: " << xs.cols() << " query points but " << out.size()
        << " output samples";
    throw std::invalid_argument(msg.str());
  }
  for (Eigen::Index j = 0; j < xs.cols(); ++j) {
    Evaluate(xs.col(j), &out[static_cast<std::size_t>(j)]);
  }
}

NearestPoint ImplicitField::NearestDistance(const Eigen::Vector3d& x) const {
  const Eigen::Vector3d y = ToBody(x);
  if (anchored_exactly_) {
    return std::visit([&](const auto& index) { return index.Nearest(y); }, index_);
  }
  // The index knows where the points were (within δ of where they are, see the header comment).
  const Eigen::Matrix3Xd& points = cloud_.positions();
  const auto squared_distance = [&](std::uint32_t i) {
    const auto c = static_cast<Eigen::Index>(i);
    return SquaredDistance(y[0] - points(0, c), y[1] - points(1, c), y[2] - points(2, c));
  };
  return std::visit(
      [&](const auto& index) {
        const NearestPoint anchor = index.Nearest(y);
        if (anchor.index == NearestPoint::kNone) return anchor;
        NearestPoint best{.distance = 0.0, .index = anchor.index};
        double best2 = squared_distance(anchor.index);
        // (1 + 1e-9): room for the rounding of the three distances in the bound.
        const double reach = (std::sqrt(best2) + anchor_drift_) * (1.0 + 1e-9);
        if (!(reach < index.radius())) return ScanNearest(points, y);
        index.ForEachWithin(y, [&](std::uint32_t i, const Eigen::Vector3d&, double) {
          const double r2 = squared_distance(i);
          // The lowest index among equals, as a scan in column order keeps.
          if (r2 < best2 || (r2 == best2 && i < best.index)) {
            best2 = r2;
            best.index = i;
          }
        });
        best.distance = std::sqrt(best2);
        return best;
      },
      index_);
}

}  // namespace dac::constraints
