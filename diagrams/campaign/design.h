#pragma once
/// The design of a campaign: the parameter values of each of its points, and the seeds of its
/// runs. Everything here is a pure function of the spec (no clock, no global state), so a
/// campaign is the same on every machine and with any number of workers.
///
///   grid            every combination of the parameters' levels, the last parameter fastest:
///                   a range of L levels is lower + k (upper − lower)/(L − 1), k = 0…L−1 (L = 1:
///                   the midpoint); a values list is its values. Size = product of the levels.
///   random          `points` points, each range uniform in [lower, upper), each list a uniform
///                   pick.
///   latin_hypercube `points` points; per parameter, the N strata [k/N, (k+1)/N) of its unit
///                   interval are hit once each (a random permutation, a uniform offset in the
///                   stratum); a list of K values takes the one at floor(c·K), c the stratum's
///                   centre, so each value is taken ⌊N/K⌋ or ⌈N/K⌉ times.
/// Ranges of integer keys are rounded to the nearest integer (after stratification).
/// Random numbers: SplitMix64 from the campaign seed (portable, unlike <random>'s
/// distributions).
///
/// Runs: index = point · seeds + replicate. The run's seed, RunSeed(seed, point, replicate),
/// is a SplitMix64 hash of the three, reduced to 53 bits (exact in a double, in JSON and CSV).

#include <cstddef>
#include <cstdint>
#include <vector>

#include <nlohmann/json.hpp>

#include "dac/diagrams/campaign/spec.h"

namespace dac::campaign {

struct Design {
  /// points[i][p]: the value of parameters[p] at point i (a JSON number, or a list's value).
  std::vector<std::vector<nlohmann::json>> points;
  std::size_t size() const { return points.size(); }
};

Design MakeDesign(const CampaignSpec& spec);

/// The SplitMix64 finaliser (a bijection of 64-bit words).
std::uint64_t Mix(std::uint64_t x);
std::uint64_t RunSeed(std::uint64_t campaign_seed, std::size_t point, int replicate);

/// SplitMix64 generator: Next() words, Uniform() in [0, 1) with 53 bits, Below(n) in [0, n).
class SplitMix64 {
 public:
  explicit SplitMix64(std::uint64_t seed) : state_(seed) {}
  std::uint64_t Next();
  double Uniform();
  std::size_t Below(std::size_t n);

 private:
  std::uint64_t state_;
};

}  // namespace dac::campaign
