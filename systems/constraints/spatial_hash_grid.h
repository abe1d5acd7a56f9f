#pragma once
/// SpatialHashGrid — a uniform hash grid over a point cloud, the NeighbourIndex
/// (neighbour_index.h) behind ImplicitField. It makes a metaball query (eq. 2) cost
/// O(neighbours) instead of O(N): only points within R of x contribute to f, and they all lie in
/// the 27 cells around x's cell when the cell size is R.
///
///   cell size   h = R (1 + 1e-9)   (a hair over R so that rounding can never put a point closer
///                                   than R two cells away)
///   cell of p   c = ⌊p / h⌋ ∈ ℤ³, |c| < 2³⁰ per axis (else Build throws and changes nothing)
///   build       O(N): one pass assigns each point a dense cell id through an open-addressing
///               table keyed by c, a counting sort then stores the points cell by cell
///               (positions copied in cell order, with their original column indices)
///   query       visits the (at most) 27 cells around ⌊x / h⌋, skipping those whose box is
///               farther than R from x; allocates nothing
///   Nearest(x)  nearest point at any distance: rings of cells of growing Chebyshev radius k
///               around x's cell, stopping when no unvisited cell can hold a closer point; if the
///               rings would probe more cells than there are points it falls back to a scan of
///               all points, so its cost is O(min(k³, N)) and O(neighbours) near the cloud
///
/// Build() on an existing grid reuses its buffers (no allocation once they are large enough).

#include <cmath>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "dac/systems/constraints/neighbour_index.h"

namespace dac::constraints {

class SpatialHashGrid {
 public:
  SpatialHashGrid() = default;
  /// Same as Build(positions, radius).
  SpatialHashGrid(const Eigen::Ref<const Eigen::Matrix3Xd>& positions, double radius);

  /// (Re)builds the grid over the 3×N positions (which must be finite). Throws
  /// std::invalid_argument for radius ≤ 0 or non-finite, or for a point whose cell coordinate
  /// does not fit (|p|/R ≥ 2³⁰), naming the point.
  void Build(const Eigen::Ref<const Eigen::Matrix3Xd>& positions, double radius);

  double radius() const { return radius_; }
  double cell_size() const { return cell_size_; }
  std::size_t size() const { return sorted_index_.size(); }
  /// Number of non-empty cells.
  std::size_t num_cells() const { return cells_.num_cells; }

  /// visit(i, x − xᵢ, ‖x − xᵢ‖²) for every i with ‖x − xᵢ‖² < R². Allocates nothing.
  template <class Visitor>
  void ForEachWithin(const Eigen::Vector3d& x, Visitor&& visit) const;

  /// Nearest point at any distance (+inf, kNone for an empty grid). See the header comment.
  NearestPoint Nearest(const Eigen::Vector3d& x) const;

 private:
  static constexpr std::uint32_t kEmpty = 0xffffffffu;
  static constexpr double kBuildLimit = 1073741824.0;  // 2^30
  static constexpr double kQueryLimit = kBuildLimit + 4.0;

  struct Slot {
    std::int32_t cx, cy, cz;
    std::uint32_t cell;  // dense cell id, kEmpty for a free slot
  };

  static std::uint32_t Hash(std::int32_t cx, std::int32_t cy, std::int32_t cz) {
    const std::uint64_t h = static_cast<std::uint32_t>(cx) * 0x9E3779B97F4A7C15ull ^
                            static_cast<std::uint32_t>(cy) * 0xC2B2AE3D27D4EB4Full ^
                            static_cast<std::uint32_t>(cz) * 0x165667B19E3779F9ull;
    return static_cast<std::uint32_t>(h >> 32);  // the well-mixed high half
  }

  // ⌊f⌋ for |f| < 2³¹ without a libm call (x86-64 baseline has no rounding instruction).
  static std::int32_t FloorToInt(double f) {
    const auto i = static_cast<std::int32_t>(f);  // truncates toward zero
    return i - static_cast<std::int32_t>(f < static_cast<double>(i));
  }

  // The non-empty cells: an open-addressing table from integer cell coordinates to a dense cell
  // id, the per-cell offsets into the sorted points, and the cells' bounding box. Build fills a
  // spare CellTable and swaps it in only once every point is known to fit, so a failed Build
  // changes nothing.
  struct CellTable {
    std::vector<Slot> slots;  // capacity a power of two, load factor ≤ 1/2
    std::uint32_t mask = 0;
    std::size_t num_cells = 0;
    std::vector<std::uint32_t> start;  // num_cells + 1 offsets into the sorted arrays
    std::vector<std::int32_t> coords;  // 3 per cell
    std::int32_t lo[3] = {0, 0, 0};    // bounding box of the non-empty cells
    std::int32_t hi[3] = {-1, -1, -1};

    void Reset(std::size_t min_capacity);
    void Rehash(std::size_t capacity);
    std::uint32_t Insert(std::int32_t cx, std::int32_t cy, std::int32_t cz);
    // Dense id of cell (cx, cy, cz), or kEmpty when no point lies in it.
    std::uint32_t Find(std::int32_t cx, std::int32_t cy, std::int32_t cz) const {
      if (slots.empty()) return kEmpty;
      std::uint32_t s = Hash(cx, cy, cz) & mask;
      while (true) {
        const Slot& slot = slots[s];
        if (slot.cell == kEmpty) return kEmpty;
        if (slot.cx == cx && slot.cy == cy && slot.cz == cz) return slot.cell;
        s = (s + 1) & mask;
      }
    }
  };

  template <class Visitor>
  void VisitCell(std::uint32_t cell, const Eigen::Vector3d& x, Visitor& visit) const {
    const std::uint32_t end = cells_.start[cell + 1];
    const double* p = sorted_points_.data() + 3 * static_cast<std::size_t>(cells_.start[cell]);
    for (std::uint32_t j = cells_.start[cell]; j < end; ++j, p += 3) {
      const double dx = x[0] - p[0];
      const double dy = x[1] - p[1];
      const double dz = x[2] - p[2];
      const double r2 = SquaredDistance(dx, dy, dz);
      if (r2 < radius2_) visit(sorted_index_[j], Eigen::Vector3d(dx, dy, dz), r2);
    }
  }

  double radius_ = 0.0;
  double radius2_ = 0.0;
  double cell_size_ = 0.0;
  double inv_cell_ = 0.0;
  struct NearestQuery;  // the state and steps of one Nearest (spatial_hash_grid.cpp)
  CellTable cells_;
  CellTable spare_;                          // build scratch, swapped with cells_
  std::vector<double> sorted_points_;        // 3 per point, cell by cell
  std::vector<std::uint32_t> sorted_index_;  // original column of each sorted point
  std::vector<std::uint32_t> point_cell_;    // build scratch: cell id of each input point
};

template <class Visitor>
void SpatialHashGrid::ForEachWithin(const Eigen::Vector3d& x, Visitor&& visit) const {
  if (cells_.num_cells == 0) return;
  double f[3];
  std::int32_t c[3];
  // Squared distance from x to the slab of the neighbouring cell at offset −1, 0, +1 per axis.
  double gap2[3][3];
  for (int a = 0; a < 3; ++a) {
    f[a] = x[a] * inv_cell_;
    if (!(std::abs(f[a]) < kQueryLimit)) return;  // NaN, or farther than R from every point
    c[a] = FloorToInt(f[a]);
    const double fl = static_cast<double>(c[a]);
    // Pruning only: a small slack keeps it conservative against rounding in f − ⌊f⌋.
    const double slack = 1e-7 + 1e-15 * std::abs(f[a]);
    const double below = std::max(0.0, (f[a] - fl) - slack) * cell_size_;
    const double above = std::max(0.0, (1.0 - (f[a] - fl)) - slack) * cell_size_;
    gap2[a][0] = below * below;
    gap2[a][1] = 0.0;
    gap2[a][2] = above * above;
  }
  for (int oz = 0; oz < 3; ++oz) {
    const std::int32_t cz = c[2] + oz - 1;
    if (cz < cells_.lo[2] || cz > cells_.hi[2]) continue;
    for (int oy = 0; oy < 3; ++oy) {
      const std::int32_t cy = c[1] + oy - 1;
      if (cy < cells_.lo[1] || cy > cells_.hi[1]) continue;
      const double g_yz = gap2[2][oz] + gap2[1][oy];
      if (g_yz >= radius2_) continue;
      for (int ox = 0; ox < 3; ++ox) {
        const std::int32_t cx = c[0] + ox - 1;
        if (cx < cells_.lo[0] || cx > cells_.hi[0]) continue;
        if (g_yz + gap2[0][ox] >= radius2_) continue;
        const std::uint32_t cell = cells_.Find(cx, cy, cz);
        if (cell != kEmpty) VisitCell(cell, x, visit);
      }
    }
  }
}

}  // namespace dac::constraints
