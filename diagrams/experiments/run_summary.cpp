#include "dac/diagrams/experiments/run_summary.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <stdexcept>

namespace dac::experiments {

namespace {
nlohmann::json OrNull(double x) { return std::isfinite(x) ? nlohmann::json(x) : nullptr; }
}  // namespace

nlohmann::json ComputeSummary(const RunLog& log, const std::vector<ModeSwitchEvent>& switches,
                              const SummaryOptions& options) {
  const std::vector<double> t = log.Column("t");
  const std::vector<double> f = log.Column("level_set");
  const std::vector<double> clearance = log.Column("clearance");
  const std::vector<double> engaged = log.Column("engaged");
  const std::size_t n = t.size();
  nlohmann::json s = nlohmann::json::object();

  nlohmann::json engage = nlohmann::json::array(), disengage = nlohmann::json::array();
  nlohmann::json engage_levels = nlohmann::json::array(),
                 disengage_levels = nlohmann::json::array();
  for (const auto& e : switches) {
    (e.engaged ? engage : disengage).push_back(e.time);
    (e.engaged ? engage_levels : disengage_levels).push_back(OrNull(e.level_set));
  }
  s["engage_times_s"] = engage;
  s["disengage_times_s"] = disengage;
  s["engage_levels"] = engage_levels;
  s["disengage_levels"] = disengage_levels;
  s["first_engage_s"] = engage.empty() ? nlohmann::json(nullptr) : engage.front();
  s["last_disengage_s"] = disengage.empty() ? nlohmann::json(nullptr) : disengage.back();

  double min_clearance = std::numeric_limits<double>::infinity();
  for (double c : clearance) {
    if (!std::isnan(c)) min_clearance = std::min(min_clearance, c);
  }
  s["min_clearance_m"] = OrNull(min_clearance);

  s["min_signed_clearance_m"] = nullptr;
  s["penetration"] = nullptr;
  s["time_inside_s"] = nullptr;
  if (log.HasColumn("signed_clearance")) {
    const std::vector<double> signed_clearance = log.Column("signed_clearance");
    double min_signed = std::numeric_limits<double>::infinity(), inside = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      if (std::isnan(signed_clearance[i])) continue;
      min_signed = std::min(min_signed, signed_clearance[i]);
      if (signed_clearance[i] < 0.0 && i + 1 < n) inside += t[i + 1] - t[i];
    }
    if (std::isfinite(min_signed)) {
      s["min_signed_clearance_m"] = min_signed;
      s["penetration"] = min_signed < 0.0;
      s["time_inside_s"] = inside;
    }
  }

  double max_torque = 0.0;
  bool has_torque = false;
  for (int c = 0; c < log.num_columns(); ++c) {
    if (log.names()[static_cast<std::size_t>(c)].rfind("tau_", 0) != 0) continue;
    for (int r = 0; r < log.num_rows(); ++r) {
      const double tau = std::fabs(log.At(r, c));
      if (!std::isnan(tau)) {
        max_torque = std::max(max_torque, tau);
        has_torque = true;
      }
    }
  }
  s["max_abs_torque_nm"] = has_torque ? OrNull(max_torque) : nlohmann::json(nullptr);

  double sum2 = 0.0, min_f = std::numeric_limits<double>::infinity();
  std::size_t count = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (engaged[i] > 0.5 && std::isfinite(f[i])) {
      sum2 += f[i] * f[i];
      min_f = std::min(min_f, f[i]);
      ++count;
    }
  }
  s["level_set_rms_engaged"] =
      count > 0 ? OrNull(std::sqrt(sum2 / static_cast<double>(count))) : nlohmann::json(nullptr);
  s["level_set_min_engaged"] = count > 0 ? OrNull(min_f) : nlohmann::json(nullptr);

  if (options.has_tracking) {
    const std::vector<double> x = log.Column("ee_x"), xd = log.Column("ee_x_des");
    double e2 = 0.0;
    for (std::size_t i = 0; i < n; ++i) e2 += (x[i] - xd[i]) * (x[i] - xd[i]);
    s["tracking_rms_m"] = n > 0 ? OrNull(std::sqrt(e2 / static_cast<double>(n))) : nullptr;
  } else {
    s["tracking_rms_m"] = nullptr;
  }

  s["settling_time_s"] = nullptr;
  s["overshoot_frac"] = nullptr;
  if (options.has_settling && n > 0) {
    const double band = options.settle_fraction * options.threshold;
    // Settling: the last row outside the band; the run settles at the next row.
    std::size_t last_out = n;  // none outside
    for (std::size_t i = 0; i < n; ++i) {
      if (!(std::fabs(f[i]) < band)) last_out = i;
    }
    if (last_out == n) {
      s["settling_time_s"] = t[0];
    } else if (last_out + 1 < n) {
      s["settling_time_s"] = t[last_out + 1];
    }
    std::size_t first = 0;
    while (first < n && !(engaged[first] > 0.5)) ++first;
    if (first < n && std::fabs(f[first]) > 0.0) {
      const double f0 = f[first], sign = f0 > 0 ? 1.0 : -1.0;
      double worst = 0.0;
      for (std::size_t i = first; i < n; ++i) worst = std::max(worst, -sign * f[i]);
      s["overshoot_frac"] = worst / std::fabs(f0);
    }
  }

  s["sim_time_s"] = options.sim_time_s;
  s["wall_time_s"] = options.wall_time_s;
  s["realtime_factor"] =
      options.wall_time_s > 0 ? OrNull(options.sim_time_s / options.wall_time_s) : nullptr;
  return s;
}

void WriteJson(const nlohmann::json& summary, const std::string& path) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error("cannot write '" + path + "'");
  out << summary.dump(2) << '\n';
  if (!out) throw std::runtime_error("writing '" + path + "' failed");
}

nlohmann::json ReadJson(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open '" + path + "'");
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::parse_error& e) {
    throw std::runtime_error(path + ": " + e.what());
  }
}

}  // namespace dac::experiments
