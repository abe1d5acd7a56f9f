#include "dac/diagrams/campaign/design.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace dac::campaign {

namespace {

nlohmann::json RangeValue(const Parameter& p, double u) {
  const double x = p.lower + u * (p.upper - p.lower);
  if (p.integer) return static_cast<long long>(std::llround(x));
  return x;
}

nlohmann::json ListValue(const Parameter& p, double u) {
  const std::size_t k = std::min(
      p.values.size() - 1, static_cast<std::size_t>(u * static_cast<double>(p.values.size())));
  return p.values[k];
}

}  // namespace

std::uint64_t Mix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

std::uint64_t RunSeed(std::uint64_t campaign_seed, std::size_t point, int replicate) {
  const std::uint64_t h = Mix(Mix(Mix(campaign_seed) ^ static_cast<std::uint64_t>(point)) ^
                              static_cast<std::uint64_t>(replicate));
  return h & ((std::uint64_t{1} << 53) - 1);
}

std::uint64_t SplitMix64::Next() {
  const std::uint64_t out = Mix(state_);
  state_ += 0x9e3779b97f4a7c15ULL;
  return out;
}

double SplitMix64::Uniform() { return static_cast<double>(Next() >> 11) * 0x1.0p-53; }

std::size_t SplitMix64::Below(std::size_t n) {
  // Rejection of the top partial block: exactly uniform.
  const std::uint64_t limit = ~std::uint64_t{0} - (~std::uint64_t{0} % n);
  std::uint64_t x = Next();
  while (x >= limit) x = Next();
  return static_cast<std::size_t>(x % n);
}

Design MakeDesign(const CampaignSpec& spec) {
  Design d;
  const std::size_t np = spec.parameters.size();
  if (spec.design.type == DesignType::kGrid) {
    std::vector<std::vector<nlohmann::json>> levels(np);
    for (std::size_t p = 0; p < np; ++p) {
      const Parameter& par = spec.parameters[p];
      if (!par.is_range) {
        levels[p] = par.values;
        continue;
      }
      const int count = par.levels > 0 ? par.levels : spec.design.levels;
      for (int k = 0; k < count; ++k) {
        const double u = count == 1 ? 0.5 : static_cast<double>(k) / (count - 1);
        levels[p].push_back(RangeValue(par, u));
      }
    }
    std::size_t total = 1;
    for (const auto& l : levels) total *= l.size();
    d.points.reserve(total);
    for (std::size_t i = 0; i < total; ++i) {
      std::vector<nlohmann::json> point(np);
      std::size_t rest = i;
      for (std::size_t p = np; p-- > 0;) {  // the last parameter fastest
        point[p] = levels[p][rest % levels[p].size()];
        rest /= levels[p].size();
      }
      d.points.push_back(std::move(point));
    }
    return d;
  }

  const auto n = static_cast<std::size_t>(spec.design.points);
  d.points.assign(n, std::vector<nlohmann::json>(np));
  for (std::size_t p = 0; p < np; ++p) {
    // One stream per parameter: adding a parameter leaves the others' values unchanged.
    SplitMix64 rng(Mix(spec.seed ^ Mix(0x5eed0000ULL + p)));
    std::vector<std::size_t> strata(n);
    std::iota(strata.begin(), strata.end(), std::size_t{0});
    if (spec.design.type == DesignType::kLatinHypercube) {
      for (std::size_t i = n; i > 1; --i) std::swap(strata[i - 1], strata[rng.Below(i)]);
    }
    const Parameter& par = spec.parameters[p];
    for (std::size_t i = 0; i < n; ++i) {
      const double u =
          spec.design.type == DesignType::kLatinHypercube
              ? (static_cast<double>(strata[i]) + rng.Uniform()) / static_cast<double>(n)
              : rng.Uniform();
      // A list takes its stratum's centre: each value is hit floor or ceil of N/K times.
      const double centre = spec.design.type == DesignType::kLatinHypercube
                                ? (static_cast<double>(strata[i]) + 0.5) / static_cast<double>(n)
                                : u;
      d.points[i][p] = par.is_range ? RangeValue(par, u) : ListValue(par, centre);
    }
  }
  return d;
}

}  // namespace dac::campaign
