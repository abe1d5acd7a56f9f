#pragma once
/// RunSummary — the figures of one experiment run, written as DIR/<name>.summary.json and
/// printed by the examples. Computed from the RunLog rows (and the exact mode switches the
/// recorder saw), with JSON null where a figure does not apply to the run:
///
///   engage_times_s, disengage_times_s   mode switches free→constrained / constrained→free (s)
///   engage_levels, disengage_levels     level_set at those instants (checks the thresholds)
///   first_engage_s, last_disengage_s    the first engage and the last disengage time (s)
///   min_clearance_m                     min over the rows of `clearance` (m)
///   min_signed_clearance_m              min over the rows of `signed_clearance` (m; < 0: the
///                                       tool went through the TRUE surface)
///   penetration                         true when some row has signed_clearance < 0
///   time_inside_s                       time with signed_clearance < 0, each such row held
///                                       until the next row (s)
///   max_abs_torque_nm                   max over the rows and joints of |tau_i| (N m)
///   level_set_rms_engaged               RMS of level_set over the rows with engaged = 1
///   level_set_min_engaged               min of level_set over those rows
///   tracking_rms_m                      RMS of ee_x − ee_x_des (runs with an x task only)
///   settling_time_s                     first t after which |level_set| < settle_fraction·T
///                                       holds to the end (runs that start off the surface)
///   overshoot_frac                      max(0, max −sign(f₀) f(t)) / |f₀|, f₀ = level_set at
///                                       the first engaged row (same runs)
///   sim_time_s, wall_time_s, realtime_factor = sim_time_s / wall_time_s
///
/// The signed-clearance figures are null for a log without a `signed_clearance` column or
/// where it is NaN throughout (a surface without a known normal).
/// Errors: a log without the required columns throws std::out_of_range naming the column.

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "dac/diagrams/experiments/run_log.h"

namespace dac::experiments {

/// One mode switch seen by the recorder at the exact instant it happened.
struct ModeSwitchEvent {
  double time = 0.0;
  bool engaged = false;  ///< the new mode
  double level_set = 0.0;
};

struct SummaryOptions {
  double threshold = 0.0;         ///< T of the controller's field, eq. (3)
  bool has_tracking = false;      ///< report tracking_rms_m
  bool has_settling = false;      ///< report settling_time_s and overshoot_frac
  double settle_fraction = 0.01;  ///< settling band, fraction of T
  double sim_time_s = 0.0;
  double wall_time_s = 0.0;
};

nlohmann::json ComputeSummary(const RunLog& log, const std::vector<ModeSwitchEvent>& switches,
                              const SummaryOptions& options);

/// Writes `summary` (pretty-printed) to `path`; throws std::runtime_error naming the path.
void WriteJson(const nlohmann::json& summary, const std::string& path);
/// Reads a JSON file; throws std::runtime_error naming the path.
nlohmann::json ReadJson(const std::string& path);

}  // namespace dac::experiments
