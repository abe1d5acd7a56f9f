#include "dac/systems/constraints/field_grid.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>

namespace dac::constraints {

namespace {

void CheckAxis(std::span<const double> c, const char* axis) {
  const std::string name = std::string("SampleFieldOnGrid: ") + axis;
  if (c.empty()) throw std::invalid_argument(name + " has no coordinates");
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (!std::isfinite(c[i])) {
      throw std::invalid_argument(name + "[" + std::to_string(i) + "] is not finite");
    }
    if (i > 0 && c[i] < c[i - 1]) {
      throw std::invalid_argument(name + " decreases at [" + std::to_string(i) + "]");
    }
  }
}

// The nodes of an axis within [p − R, p + R]: [first, last), empty if none.
std::pair<std::size_t, std::size_t> Reach(std::span<const double> c, double p, double radius) {
  const auto first = std::lower_bound(c.begin(), c.end(), p - radius);
  const auto last = std::upper_bound(first, c.end(), p + radius);
  return {static_cast<std::size_t>(first - c.begin()), static_cast<std::size_t>(last - c.begin())};
}

}  // namespace

std::vector<double> SampleFieldOnGrid(const ImplicitField& field, std::span<const double> xs,
                                      std::span<const double> ys, std::span<const double> zs) {
  CheckAxis(xs, "xs");
  CheckAxis(ys, "ys");
  CheckAxis(zs, "zs");
  const double nodes = static_cast<double>(xs.size()) * static_cast<double>(ys.size()) *
                       static_cast<double>(zs.size());
  if (nodes > static_cast<double>(std::numeric_limits<std::int32_t>::max())) {
    throw std::invalid_argument("SampleFieldOnGrid: " + std::to_string(nodes) +
                                " nodes (more than 2^31)");
  }
  const std::size_t nx = xs.size(), nxy = xs.size() * ys.size();
  std::vector<double> sum(static_cast<std::size_t>(nodes), 0.0);
  const Eigen::Matrix3Xd points = field.WorldPositions();
  const WendlandKernel& kernel = field.kernel();
  const double radius = kernel.radius(), radius2 = radius * radius;
  for (Eigen::Index c = 0; c < points.cols(); ++c) {
    const Eigen::Vector3d p = points.col(c);
    const auto [i0, i1] = Reach(xs, p.x(), radius);
    const auto [j0, j1] = Reach(ys, p.y(), radius);
    const auto [k0, k1] = Reach(zs, p.z(), radius);
    for (std::size_t k = k0; k < k1; ++k) {
      const double dz = zs[k] - p.z();
      for (std::size_t j = j0; j < j1; ++j) {
        const double dy = ys[j] - p.y();
        double* row = sum.data() + j * nx + k * nxy;
        for (std::size_t i = i0; i < i1; ++i) {
          // x − xᵢ as Value forms it; ψ only within R (eq. 1).
          const double dx = xs[i] - p.x();
          const double r2 = dx * dx + dy * dy + dz * dz;
          if (r2 < radius2) row[i] += kernel.Value(std::sqrt(r2));
        }
      }
    }
  }
  const double threshold = field.threshold();
  for (double& f : sum) f = threshold - f;  // eq. (2)
  return sum;
}

std::vector<double> UniformCoordinates(double lower, double step, int count) {
  std::vector<double> c(static_cast<std::size_t>(std::max(count, 0)));
  for (int i = 0; i < count; ++i) c[static_cast<std::size_t>(i)] = lower + step * i;
  return c;
}

}  // namespace dac::constraints
