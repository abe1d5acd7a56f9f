#pragma once
/// Argument checks shared by the primitives' constructors. Each throws std::invalid_argument
/// whose message names the block, the argument and the offending value (or entry and sizes),
/// e.g. "Gain: argument 'K' has a non-finite entry K(1, 0) = nan".
/// A public header because a public template calls them (AbstractZeroOrderHold<T>'s
/// constructor); they are not part of the API (namespace internal).

#include <string>

#include <Eigen/Core>

namespace dac::systems::internal {

/// A double printed with enough digits to tell it apart ("0.1", "1e-09", "nan", "inf").
std::string FormatNumber(double value);

[[noreturn]] void ThrowArgument(const char* block, const char* argument, const std::string& what);

/// size ≥ 1.
void CheckPositiveSize(const char* block, const char* argument, int size);
/// Every entry finite.
void CheckFinite(const char* block, const char* argument,
                 const Eigen::Ref<const Eigen::MatrixXd>& value);
/// No entry NaN (infinities allowed).
void CheckNotNan(const char* block, const char* argument,
                 const Eigen::Ref<const Eigen::MatrixXd>& value);
/// A finite period > 0.
void CheckPeriod(const char* block, const char* argument, double period);
/// A finite offset ≥ 0.
void CheckOffset(const char* block, const char* argument, double offset);
/// value.size() == expected.
void CheckSize(const char* block, const char* argument, Eigen::Index size, Eigen::Index expected,
               const char* expected_from);

}  // namespace dac::systems::internal
