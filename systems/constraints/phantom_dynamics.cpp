#include "dac/systems/constraints/phantom_dynamics.h"

#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include <Eigen/Geometry>

namespace dac::constraints {

using systems::Context;
using systems::DependencyTicket;

namespace {

constexpr double kMaxPoints = 4e6;

[[noreturn]] void Bad(const std::string& what) {
  throw std::invalid_argument("PhantomDynamics: " + what);
}

// Points per axis of a centred grid covering [−half, half].
Eigen::Index GridCount(double half, double spacing) {
  return static_cast<Eigen::Index>(std::floor(2.0 * half / spacing + 1e-9)) + 1;
}

PhantomOptions Validated(const PhantomOptions& o) {
  systems::CheckOptionFields("PhantomDynamics", o);  // every range and rule of VisitFields
  const double nu = std::floor(2.0 * o.half_width / o.spacing) + 1.0;
  const double nv =
      o.shape == PhantomShape::kRectangle ? std::floor(2.0 * o.half_length / o.spacing) + 1.0 : nu;
  if (nu * nv > kMaxPoints) {
    std::ostringstream msg;
    msg << "options.spacing = " << o.spacing << " gives " << nu << " x " << nv
        << " grid points, more than " << kMaxPoints;
    Bad(msg.str());
  }
  return o;
}

}  // namespace

PhantomDynamics::PhantomDynamics(const PhantomOptions& options)
    : options_(Validated(options)),
      actuator_(DeclareVectorInputPort("actuator", 1)),
      cloud_output_(DeclareAbstractOutputPort<PointCloud>(
          "cloud", BuildSurface(), &PhantomDynamics::CalcCloud,
          {DependencyTicket::time(), DependencyTicket::xc(), DependencyTicket::input(actuator_)})),
      markers_output_(DeclareVectorOutputPort(
          "markers", 3 * num_markers(), &PhantomDynamics::CalcMarkers, {DependencyTicket::xc()})),
      displacement_output_(DeclareVectorOutputPort(
          "displacement", 2, &PhantomDynamics::CalcDisplacement, {DependencyTicket::xc()})) {
  DeclareContinuousState(Eigen::Vector2d(options_.initial_displacement, options_.initial_velocity));
}

PointCloud PhantomDynamics::BuildSurface() {
  normal_ = options_.normal.normalized();
  // First tangent: the x axis (or y, if the normal is close to x) projected onto the plane.
  const Eigen::Vector3d e =
      std::abs(normal_.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  tangent_u_ = (e - e.dot(normal_) * normal_).normalized();
  tangent_v_ = normal_.cross(tangent_u_);

  // The rest surface: a centred grid of the given spacing (the dome keeps the disc inside a).
  const double s = options_.spacing;
  const Eigen::Index nu = GridCount(options_.half_width, s);
  const Eigen::Index nv =
      options_.shape == PhantomShape::kRectangle ? GridCount(options_.half_length, s) : nu;
  std::vector<Eigen::Vector2d> uv;
  uv.reserve(static_cast<std::size_t>(nu * nv));
  for (Eigen::Index j = 0; j < nv; ++j) {
    for (Eigen::Index i = 0; i < nu; ++i) {
      const double u = (static_cast<double>(i) - 0.5 * static_cast<double>(nu - 1)) * s;
      const double v = (static_cast<double>(j) - 0.5 * static_cast<double>(nv - 1)) * s;
      if (options_.shape == PhantomShape::kDome &&
          u * u + v * v > options_.half_width * options_.half_width * (1.0 + 1e-12)) {
        continue;
      }
      uv.emplace_back(u, v);
    }
  }
  const auto n = static_cast<Eigen::Index>(uv.size());
  rest_.resize(3, n);
  weights_.resize(n);
  for (Eigen::Index k = 0; k < n; ++k) {
    const Eigen::Vector2d& p = uv[static_cast<std::size_t>(k)];
    rest_.col(k) = RestPoint(p.x(), p.y());
    weights_[k] = Weight(p.x(), p.y());
  }
  const auto m = static_cast<Eigen::Index>(options_.marker_offsets.size());
  marker_rest_.resize(3, m);
  marker_weights_.resize(m);
  for (Eigen::Index k = 0; k < m; ++k) {
    const Eigen::Vector2d& p = options_.marker_offsets[static_cast<std::size_t>(k)];
    marker_rest_.col(k) = RestPoint(p.x(), p.y());
    marker_weights_[k] = Weight(p.x(), p.y());
  }

  // The model cloud has the output's final size, so evaluations never resize it.
  PointCloud model(rest_, Eigen::Matrix3Xd::Zero(3, n), Eigen::Matrix3Xd::Zero(3, n));
  model.set_frame(options_.frame);
  return model;
}

Eigen::Vector3d PhantomDynamics::RestPoint(double u, double v) const {
  double h = 0.0;
  if (options_.shape == PhantomShape::kDome) {
    const double rs = options_.dome_radius;
    h = std::sqrt(std::max(0.0, rs * rs - u * u - v * v)) - rs;  // apex at the centre
  }
  return options_.centre + u * tangent_u_ + v * tangent_v_ + h * normal_;
}

double PhantomDynamics::Weight(double u, double v) const {
  const double a = options_.half_width;
  const double b = options_.shape == PhantomShape::kRectangle ? options_.half_length : a;
  const double rho = std::hypot(u / a, v / b);
  const double w_rim = options_.rim_fraction;
  if (rho >= 1.0) return w_rim;
  const double c = std::cos(0.5 * std::numbers::pi * rho);
  return w_rim + (1.0 - w_rim) * c * c;
}

double PhantomDynamics::Acceleration(double u, double z, double zdot) const {
  const double w = options_.natural_frequency;
  return w * w * (u - z) - 2.0 * options_.damping_ratio * w * zdot;  // z̈ = ω²(u − z) − 2ζω ż
}

void PhantomDynamics::DoCalcTimeDerivatives(const Context& context,
                                            Eigen::Ref<Eigen::VectorXd> derivatives) const {
  const auto x = context.get_continuous_state();
  const double u = actuator_.Eval(context)[0];
  derivatives[0] = x[1];
  derivatives[1] = Acceleration(u, x[0], x[1]);
}

void PhantomDynamics::CalcCloud(const Context& context, PointCloud* cloud) const {
  const auto x = context.get_continuous_state();
  const double z = x[0];
  const double zdot = x[1];
  const double zddot = Acceleration(actuator_.Eval(context)[0], z, zdot);
  cloud->Refill(rest_.cols(), true, true,
                [&](Eigen::Matrix3Xd& p, Eigen::Matrix3Xd& v, Eigen::Matrix3Xd& a) {
                  // Column-major 3×N on raw pointers (the compiler vectorises it; Eigen's
                  // fixed-size column expressions at every i did not).
                  const double* __restrict rest = rest_.data();
                  const double* __restrict weight = weights_.data();
                  double* __restrict xp = p.data();
                  double* __restrict xv = v.data();
                  double* __restrict xa = a.data();
                  const double n[3] = {normal_.x(), normal_.y(), normal_.z()};
                  for (Eigen::Index i = 0; i < rest_.cols(); ++i) {
                    const double w = weight[i];
                    for (int k = 0; k < 3; ++k) {
                      xp[3 * i + k] = rest[3 * i + k] + (z * w) * n[k];  // xᵢ = pᵢ + z wᵢ n
                      xv[3 * i + k] = (zdot * w) * n[k];                 // ẋᵢ = ż wᵢ n
                      xa[3 * i + k] = (zddot * w) * n[k];                // ẍᵢ = z̈ wᵢ n
                    }
                  }
                });
  cloud->set_timestamp(context.get_time());
  if (cloud->frame() != options_.frame) cloud->set_frame(options_.frame);
}

void PhantomDynamics::CalcMarkers(const Context& context, Eigen::VectorXd* markers) const {
  const double z = context.get_continuous_state()[0];
  for (Eigen::Index k = 0; k < marker_rest_.cols(); ++k) {
    markers->segment<3>(3 * k) = marker_rest_.col(k) + (z * marker_weights_[k]) * normal_;
  }
}

void PhantomDynamics::CalcDisplacement(const Context& context, Eigen::VectorXd* out) const {
  *out = context.get_continuous_state();
}

}  // namespace dac::constraints
