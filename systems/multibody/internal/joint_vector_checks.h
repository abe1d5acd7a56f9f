#pragma once
// Argument checks shared by the plants (MultibodyPlant, simbody::SimbodyPlant). Not installed.

#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/Core>

namespace dac::multibody::internal {

/// Throws std::invalid_argument "<who>: <what> ..." unless `x` has size n (or is empty, when
/// `allow_empty`) and finite entries (also >= 0, when `nonnegative`).
inline void CheckJointVector(const char* who, const char* what,
                             const Eigen::Ref<const Eigen::VectorXd>& x, int n,
                             const std::string& model_name, bool allow_empty, bool nonnegative) {
  auto fail = [who](const std::string& message) {
    throw std::invalid_argument(std::string(who) + ": " + message);
  };
  if (allow_empty && x.size() == 0) return;
  if (x.size() != n) {
    fail(std::string(what) + " has size " + std::to_string(x.size()) + ", model '" + model_name +
         "' has " + std::to_string(n) + " joints");
  }
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    if (!std::isfinite(x[i]) || (nonnegative && x[i] < 0.0)) {
      fail(std::string(what) + "[" + std::to_string(i) + "] = " + std::to_string(x[i]) +
           (nonnegative ? ": must be finite and >= 0" : ": must be finite"));
    }
  }
}

}  // namespace dac::multibody::internal
