#pragma once
/// VectorLogger — records its vector input with the time of each sample.
///
///   input:   u (vector[n])
///   outputs: none
///   storage: a Log in the context's scratch space (per context; not state, so logging never
///            invalidates anything and a Simulator run leaves the log in its context)
///
///   periodic:  a sample (t_k, u(t_k)) at every t_k = offset + k·period (a publish event, so it
///              sees the values after that instant's discrete and unrestricted updates)
///   per step:  a sample after Simulator::Initialize and after every simulator step
///
/// Appending a sample allocates only when the log outgrows its capacity (amortised doubling);
/// Reserve() removes even that.
///
/// Errors: size < 1, period ≤ 0 or non-finite, offset < 0 throw std::invalid_argument naming
/// the argument. WriteCsv: a wrong number of column names, or a name with a comma, quote or line
/// break, throws std::invalid_argument; a file that cannot be written throws std::runtime_error
/// naming the path and the system's reason.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "dac/systems/framework/leaf_system.h"

namespace dac::systems {

class VectorLogger final : public LeafSystem {
 public:
  /// The samples of one context.
  class Log {
   public:
    explicit Log(int size = 0) : size_(size) {}
    int size() const { return size_; }
    int num_samples() const { return static_cast<int>(times_.size()); }
    /// Sample times, in the order recorded.
    Eigen::Map<const Eigen::VectorXd> sample_times() const {
      return {times_.data(), static_cast<Eigen::Index>(times_.size())};
    }
    /// size × num_samples: column k is the value at sample_times()[k].
    Eigen::Map<const Eigen::MatrixXd> data() const {
      return {data_.data(), size_, static_cast<Eigen::Index>(times_.size())};
    }
    void Append(double time, const Eigen::Ref<const Eigen::VectorXd>& value);
    void Clear();
    void Reserve(int num_samples);

   private:
    int size_;
    std::vector<double> times_;
    std::vector<double> data_;
  };

  /// Logs every `publish_period` seconds, from `offset` on.
  VectorLogger(int size, double publish_period, double offset = 0.0);
  /// Logs after every simulator step.
  explicit VectorLogger(int size);

  const InputPortOf<Eigen::VectorXd>& get_input_port() const { return u_; }
  int size() const { return size_; }
  bool is_periodic() const { return period_ > 0.0; }
  /// 0 for a per-step logger.
  double publish_period() const { return period_; }

  /// The log held in `context` (this logger's context, or a root context containing it).
  const Log& GetLog(const Context& context) const;
  void ClearLog(const Context& context) const;
  /// Moves the samples out of the log held in `context` (no copy: the returned Log owns the
  /// buffers); that log is empty afterwards and logging goes on into it.
  Log TakeLog(const Context& context) const;
  void ReserveLog(const Context& context, int num_samples) const;

  /// Writes "time,<column_names...>" and then one row per sample (shortest round-trip decimal).
  /// column_names must have size() entries.
  void WriteCsv(const Context& context, const std::string& path,
                const std::vector<std::string>& column_names) const;
  /// The same, with columns named u0, u1, …
  void WriteCsv(const Context& context, const std::string& path) const;

 private:
  void Record(const Context& context) const;
  Log& MutableLog(const Context& context) const;

  int size_;
  double period_ = 0.0;
  InputPortOf<Eigen::VectorXd> u_;
  int scratch_index_ = -1;
};

}  // namespace dac::systems
