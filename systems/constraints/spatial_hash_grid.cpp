#include "dac/systems/constraints/spatial_hash_grid.h"

#include <algorithm>
#include <bit>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace dac::constraints {

SpatialHashGrid::SpatialHashGrid(const Eigen::Ref<const Eigen::Matrix3Xd>& positions,
                                 double radius) {
  Build(positions, radius);
}

void SpatialHashGrid::CellTable::Reset(std::size_t min_capacity) {
  num_cells = 0;
  start.clear();
  coords.clear();
  lo[0] = lo[1] = lo[2] = std::numeric_limits<std::int32_t>::max();
  hi[0] = hi[1] = hi[2] = std::numeric_limits<std::int32_t>::min();
  if (slots.size() < min_capacity) {
    Rehash(min_capacity);
  } else {
    std::fill(slots.begin(), slots.end(), Slot{0, 0, 0, kEmpty});
    mask = static_cast<std::uint32_t>(slots.size() - 1);
  }
}

void SpatialHashGrid::CellTable::Rehash(std::size_t capacity) {
  slots.assign(capacity, Slot{0, 0, 0, kEmpty});
  mask = static_cast<std::uint32_t>(capacity - 1);
  for (std::size_t id = 0; id < num_cells; ++id) {
    const std::int32_t* c = &coords[3 * id];
    std::uint32_t s = Hash(c[0], c[1], c[2]) & mask;
    while (slots[s].cell != kEmpty) s = (s + 1) & mask;
    slots[s] = Slot{c[0], c[1], c[2], static_cast<std::uint32_t>(id)};
  }
}

std::uint32_t SpatialHashGrid::CellTable::Insert(std::int32_t cx, std::int32_t cy,
                                                 std::int32_t cz) {
  std::uint32_t s = Hash(cx, cy, cz) & mask;
  while (true) {
    const Slot& slot = slots[s];
    if (slot.cell == kEmpty) break;
    if (slot.cx == cx && slot.cy == cy && slot.cz == cz) return slot.cell;
    s = (s + 1) & mask;
  }
  // A new cell: keep the load factor at or below 1/2.
  if (2 * (num_cells + 1) > slots.size()) {
    Rehash(2 * slots.size());
    s = Hash(cx, cy, cz) & mask;
    while (slots[s].cell != kEmpty) s = (s + 1) & mask;
  }
  const auto id = static_cast<std::uint32_t>(num_cells++);
  slots[s] = Slot{cx, cy, cz, id};
  coords.push_back(cx);
  coords.push_back(cy);
  coords.push_back(cz);
  start.push_back(0);  // becomes this cell's point count
  const std::int32_t c[3] = {cx, cy, cz};
  for (int a = 0; a < 3; ++a) {
    lo[a] = std::min(lo[a], c[a]);
    hi[a] = std::max(hi[a], c[a]);
  }
  return id;
}

void SpatialHashGrid::Build(const Eigen::Ref<const Eigen::Matrix3Xd>& positions, double radius) {
  internal::CheckIndexArguments("SpatialHashGrid", positions.cols(), radius);
  const auto n = static_cast<std::size_t>(positions.cols());
  const double cell_size = radius * (1.0 + 1e-9);
  const double inv_cell = 1.0 / cell_size;

  // Pass 1: the cell of every point, into the spare table (so that a throw changes nothing).
  CellTable& t = spare_;
  t.Reset(std::bit_ceil(std::max<std::size_t>(64, n / 8)));
  point_cell_.resize(n);
  std::int32_t prev[3] = {0, 0, 0};
  std::uint32_t prev_cell = kEmpty;
  for (std::size_t i = 0; i < n; ++i) {
    const auto col = static_cast<Eigen::Index>(i);
    const double f[3] = {positions(0, col) * inv_cell, positions(1, col) * inv_cell,
                         positions(2, col) * inv_cell};
    if (!(std::abs(f[0]) < kBuildLimit && std::abs(f[1]) < kBuildLimit &&
          std::abs(f[2]) < kBuildLimit)) {
      const int a = std::abs(f[0]) < kBuildLimit ? (std::abs(f[1]) < kBuildLimit ? 2 : 1) : 0;
      std::ostringstream msg;
      msg.precision(17);
      msg << "SpatialHashGrid::Build: point " << i << " of " << n << " has coordinate "
          << "xyz"[a] << " = " << positions(a, col)
          << ", which is not finite or lies beyond 2^30 cells of size " << cell_size;
      throw std::invalid_argument(msg.str());
    }
    const std::int32_t c[3] = {FloorToInt(f[0]), FloorToInt(f[1]), FloorToInt(f[2])};
    // Clouds usually come in spatially coherent order: reuse the previous point's cell.
    if (prev_cell == kEmpty || c[0] != prev[0] || c[1] != prev[1] || c[2] != prev[2]) {
      prev_cell = t.Find(c[0], c[1], c[2]);  // inline fast path: the cell usually exists
      if (prev_cell == kEmpty) prev_cell = t.Insert(c[0], c[1], c[2]);
      prev[0] = c[0];
      prev[1] = c[1];
      prev[2] = c[2];
    }
    point_cell_[i] = prev_cell;
    ++t.start[prev_cell];
  }
  if (t.num_cells == 0) {
    t.lo[0] = t.lo[1] = t.lo[2] = 0;
    t.hi[0] = t.hi[1] = t.hi[2] = -1;
  }
  // Every point fits: from here on nothing throws (short of bad_alloc).
  std::swap(cells_, spare_);
  radius_ = radius;
  radius2_ = radius * radius;
  cell_size_ = cell_size;
  inv_cell_ = inv_cell;

  // Pass 2: counting sort by cell id.
  CellTable& c = cells_;
  std::uint32_t sum = 0;
  for (std::size_t k = 0; k < c.num_cells; ++k) {
    const std::uint32_t count = c.start[k];
    c.start[k] = sum;
    sum += count;
  }
  c.start.push_back(sum);
  sorted_points_.resize(3 * n);
  sorted_index_.resize(n);
  const double* src = positions.data();
  const Eigen::Index stride = positions.outerStride();
  for (std::size_t i = 0; i < n; ++i, src += stride) {
    const std::uint32_t j = c.start[point_cell_[i]]++;
    double* dst = sorted_points_.data() + 3 * static_cast<std::size_t>(j);
    dst[0] = src[0];
    dst[1] = src[1];
    dst[2] = src[2];
    sorted_index_[j] = static_cast<std::uint32_t>(i);
  }
  // Each start has moved to the next cell's start: shift back.
  for (std::size_t k = c.num_cells; k-- > 1;) c.start[k] = c.start[k - 1];
  if (c.num_cells > 0) c.start[0] = 0;
}

// One Nearest query: the best point so far, the cells probed, and the steps of the ring search.
// Its steps are forced inline: Nearest is a hot path, and out of line the running best would
// live in memory (measured: 3% slower on BM_Nearest/grid).
struct SpatialHashGrid::NearestQuery {
  const SpatialHashGrid& grid;
  const CellTable& t;
  const Eigen::Vector3d& x;
  const std::size_t probe_limit;
  NearestPoint best;
  double best2 = std::numeric_limits<double>::infinity();
  std::size_t probes = 0;

  NearestQuery(const SpatialHashGrid& g, const Eigen::Vector3d& query)
      : grid(g), t(g.cells_), x(query), probe_limit(2 * g.size() + 64) {}

  [[gnu::always_inline]] void ScanCell(std::uint32_t cell) {
    const double* p = grid.sorted_points_.data() + 3 * static_cast<std::size_t>(t.start[cell]);
    for (std::uint32_t j = t.start[cell]; j < t.start[cell + 1]; ++j, p += 3) {
      const double r2 = SquaredDistance(x[0] - p[0], x[1] - p[1], x[2] - p[2]);
      if (r2 < best2) {
        best2 = r2;
        best.index = grid.sorted_index_[j];
      }
    }
  }

  [[gnu::always_inline]] NearestPoint ScanAll() {
    best2 = std::numeric_limits<double>::infinity();
    for (std::uint32_t cell = 0; cell < t.num_cells; ++cell) ScanCell(cell);
    return Result();
  }

  NearestPoint Result() {
    best.distance = std::sqrt(best2);
    return best;
  }

  // Squared distance from x to the slab of cell i along one axis (0 inside): a lower bound,
  // shrunk by a slack well above rounding so that pruning never drops a closer point.
  [[gnu::always_inline]] double Gap2(int a, std::int64_t i) const {
    const double h = grid.cell_size_;
    const double lo = static_cast<double>(i) * h - x[a];
    const double hi = x[a] - static_cast<double>(i + 1) * h;
    const double slack = 1e-9 * h + 1e-15 * (std::abs(x[a]) + std::abs(lo));
    const double g = std::max(0.0, std::max(lo, hi) - slack);
    return g * g;
  }

  [[gnu::always_inline]] void Probe(std::int64_t ix, std::int64_t iy, std::int64_t iz,
                                    double g_yz) {
    if (g_yz + Gap2(0, ix) >= best2) return;  // this cell cannot hold a closer point
    ++probes;
    const std::uint32_t cell = t.Find(static_cast<std::int32_t>(ix), static_cast<std::int32_t>(iy),
                                      static_cast<std::int32_t>(iz));
    if (cell != kEmpty) ScanCell(cell);
  }

  // The cells of ring k around cell c (its shell of cells at Chebyshev distance k) that can hold
  // a closer point; true when the probes passed the limit (then a plain scan is cheaper).
  [[gnu::always_inline]] bool ScanRing(const std::int64_t (&c)[3], std::int64_t k) {
    const std::int64_t z0 = std::max<std::int64_t>(c[2] - k, t.lo[2]);
    const std::int64_t z1 = std::min<std::int64_t>(c[2] + k, t.hi[2]);
    const std::int64_t y0 = std::max<std::int64_t>(c[1] - k, t.lo[1]);
    const std::int64_t y1 = std::min<std::int64_t>(c[1] + k, t.hi[1]);
    const std::int64_t x0 = std::max<std::int64_t>(c[0] - k, t.lo[0]);
    const std::int64_t x1 = std::min<std::int64_t>(c[0] + k, t.hi[0]);
    for (std::int64_t iz = z0; iz <= z1; ++iz) {
      const double g_z = Gap2(2, iz);
      if (g_z >= best2) continue;
      for (std::int64_t iy = y0; iy <= y1; ++iy) {
        ++probes;  // a row costs work even when it probes nothing
        // Far from a sparse cloud the rings cost more than a plain scan: fall back to it.
        if (probes > probe_limit) return true;
        const double g_yz = g_z + Gap2(1, iy);
        if (g_yz >= best2) continue;
        if (std::abs(iz - c[2]) == k || std::abs(iy - c[1]) == k) {
          for (std::int64_t ix = x0; ix <= x1 && probes <= probe_limit; ++ix) {
            Probe(ix, iy, iz, g_yz);
          }
        } else {
          if (c[0] - k >= t.lo[0]) Probe(c[0] - k, iy, iz, g_yz);
          if (k > 0 && c[0] + k <= t.hi[0]) Probe(c[0] + k, iy, iz, g_yz);
        }
      }
    }
    return probes > probe_limit;
  }
};

NearestPoint SpatialHashGrid::Nearest(const Eigen::Vector3d& x) const {
  NearestPoint best;
  if (size() == 0) return best;
  if (!x.allFinite()) {
    best.distance = std::numeric_limits<double>::quiet_NaN();
    return best;
  }
  const CellTable& t = cells_;
  NearestQuery query(*this, x);
  std::int64_t c[3];
  std::int64_t k0 = 0;    // first ring that can touch a non-empty cell
  std::int64_t kmax = 0;  // last ring that can touch a non-empty cell
  for (int a = 0; a < 3; ++a) {
    const double f = x[a] * inv_cell_;
    if (!(std::abs(f) < kQueryLimit)) return query.ScanAll();
    c[a] = FloorToInt(f);
    k0 = std::max({k0, t.lo[a] - c[a], c[a] - t.hi[a]});
    kmax = std::max({kmax, c[a] - t.lo[a], t.hi[a] - c[a]});
  }
  for (std::int64_t k = k0; k <= kmax; ++k) {
    // Every cell of ring k is at least (k − 1) h from x (x lies inside its own cell).
    const double bound =
        static_cast<double>(std::max<std::int64_t>(0, k - 1)) * cell_size_ * (1.0 - 1e-9);
    if (query.best2 <= bound * bound) break;
    if (query.ScanRing(c, k)) return query.ScanAll();
  }
  return query.Result();
}

}  // namespace dac::constraints
