#include "dac/systems/visualization/level_surface.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <unordered_map>

#include "dac/systems/constraints/field_grid.h"

namespace dac::visualization {
namespace {

// Cube corner c (bit 0: +x, bit 1: +y, bit 2: +z). The six Kuhn tetrahedra: 0 → e_a → e_a + e_b
// → 7 for each order (a, b, c) of the axes. Every edge joins corners ordered componentwise.
constexpr std::array<std::array<int, 4>, 6> kTetrahedra{
    {{0, 1, 3, 7}, {0, 1, 5, 7}, {0, 2, 3, 7}, {0, 2, 6, 7}, {0, 4, 5, 7}, {0, 4, 6, 7}}};

class Grid {
 public:
  Grid(const Eigen::Vector3d& lower, double cell, const Eigen::Array3i& cells)
      : lower_(lower), cell_(cell), n_(cells + 1) {}
  std::int64_t Index(int i, int j, int k) const {
    return i + static_cast<std::int64_t>(n_.x()) * (j + static_cast<std::int64_t>(n_.y()) * k);
  }
  Eigen::Vector3d Point(int i, int j, int k) const {
    return lower_ + cell_ * Eigen::Vector3d(i, j, k);
  }
  const Eigen::Array3i& corners() const { return n_; }

 private:
  Eigen::Vector3d lower_;
  double cell_;
  Eigen::Array3i n_;
};

class Builder {
 public:
  explicit Builder(SurfaceMesh* mesh) : mesh_(mesh) {}

  // The vertex on the grid edge a–b (a < b componentwise), made once.
  std::uint32_t Vertex(std::int64_t a, int direction, const Eigen::Vector3d& pa, double sa,
                       const Eigen::Vector3d& pb, double sb) {
    const std::uint64_t key = static_cast<std::uint64_t>(a) * 8u + static_cast<unsigned>(direction);
    auto [it, inserted] = vertices_.try_emplace(key, 0u);
    if (inserted) {
      const double t = sa / (sa - sb);  // sa and sb have opposite signs (or sb = 0 side)
      const Eigen::Vector3d p = pa + t * (pb - pa);
      it->second = static_cast<std::uint32_t>(mesh_->num_vertices());
      mesh_->vertices.insert(mesh_->vertices.end(), {p.x(), p.y(), p.z()});
    }
    return it->second;
  }

  // A triangle wound so that its normal points along `towards_positive`. The winding is decided
  // on `m0`, `m1`, `m2`, the midpoints of the grid edges the vertices lie on: they span a proper
  // triangle (or parallelogram) of the tetrahedron even when interpolated vertices coincide at a
  // corner where f = level, so a degenerate triangle is still wound like its neighbours.
  void Triangle(std::uint32_t i, std::uint32_t j, std::uint32_t k, const Eigen::Vector3d& m0,
                const Eigen::Vector3d& m1, const Eigen::Vector3d& m2,
                const Eigen::Vector3d& towards_positive) {
    if ((m1 - m0).cross(m2 - m0).dot(towards_positive) < 0.0) std::swap(j, k);
    mesh_->indices.insert(mesh_->indices.end(), {i, j, k});
  }

 private:
  SurfaceMesh* mesh_;
  std::unordered_map<std::uint64_t, std::uint32_t> vertices_;
};

void CheckPositive(double value, const char* what) {
  if (!std::isfinite(value) || value <= 0.0) {
    throw std::invalid_argument(std::string(what) + " must be positive and finite, is " +
                                std::to_string(value));
  }
}

}  // namespace

SurfaceMesh ExtractLevelSurface(const constraints::ImplicitField& field,
                                const Eigen::AlignedBox3d& region, double cell_size, double level) {
  CheckPositive(cell_size, "ExtractLevelSurface: cell_size");
  if (!std::isfinite(level)) {
    throw std::invalid_argument("ExtractLevelSurface: level is not finite");
  }
  if (region.isEmpty() || !region.min().allFinite() || !region.max().allFinite()) {
    throw std::invalid_argument("ExtractLevelSurface: region is empty or not finite");
  }
  SurfaceMesh mesh;
  if (field.cloud().empty()) return mesh;  // f = T everywhere

  const Eigen::Array3d extent = (region.max() - region.min()).array() / cell_size;
  const Eigen::Array3d cells_d = extent.ceil().max(1.0);
  if ((cells_d + 1.0).prod() > static_cast<double>(std::numeric_limits<std::int32_t>::max())) {
    throw std::invalid_argument("ExtractLevelSurface: region / cell_size gives " +
                                std::to_string((cells_d + 1.0).prod()) +
                                " grid corners (more than 2^31)");
  }
  const Eigen::Array3i cells = cells_d.cast<int>();
  const Grid grid(region.min(), cell_size, cells);
  const Eigen::Array3i& n = grid.corners();

  // s = f − level at every corner, f = T − Σᵢ ψ(‖x − xᵢ‖) over the points within R (eq. 2),
  // accumulated point by point into the corners within R of each (SampleFieldOnGrid).
  const Eigen::Vector3d& lower = region.min();
  std::vector<double> s = constraints::SampleFieldOnGrid(
      field, constraints::UniformCoordinates(lower.x(), cell_size, n.x()),
      constraints::UniformCoordinates(lower.y(), cell_size, n.y()),
      constraints::UniformCoordinates(lower.z(), cell_size, n.z()));
  for (double& v : s) v -= level;

  Builder builder(&mesh);
  std::array<std::int64_t, 8> index{};
  std::array<Eigen::Vector3d, 8> point;
  std::array<double, 8> value{};
  for (int k = 0; k < cells.z(); ++k) {
    for (int j = 0; j < cells.y(); ++j) {
      for (int i = 0; i < cells.x(); ++i) {
        int negative = 0;
        for (int c = 0; c < 8; ++c) {
          const int di = c & 1, dj = (c >> 1) & 1, dk = (c >> 2) & 1;
          index[c] = grid.Index(i + di, j + dj, k + dk);
          value[c] = s[static_cast<std::size_t>(index[c])];
          negative += value[c] < 0.0 ? 1 : 0;
        }
        if (negative == 0 || negative == 8) continue;  // no crossing in this cube
        for (int c = 0; c < 8; ++c) {
          point[c] = grid.Point(i + (c & 1), j + ((c >> 1) & 1), k + ((c >> 2) & 1));
        }
        for (const auto& tet : kTetrahedra) {
          std::array<int, 4> inside{}, outside{};
          int ni = 0, no = 0;
          for (int c : tet) {
            if (value[c] < 0.0) {
              inside[ni++] = c;
            } else {
              outside[no++] = c;
            }
          }
          if (ni == 0 || no == 0) continue;
          // From the centroid of the inside corners to that of the outside ones: the level
          // plane of the linear interpolant separates the two groups, so this has a positive
          // component along its gradient.
          Eigen::Vector3d inside_centroid = Eigen::Vector3d::Zero();
          Eigen::Vector3d outside_centroid = Eigen::Vector3d::Zero();
          for (int m = 0; m < ni; ++m) inside_centroid += point[inside[m]];
          for (int m = 0; m < no; ++m) outside_centroid += point[outside[m]];
          const Eigen::Vector3d towards_positive = outside_centroid / no - inside_centroid / ni;
          const auto edge = [&](int a, int b) {
            if (a > b) std::swap(a, b);  // corner a ≤ corner b componentwise (Kuhn edges)
            return builder.Vertex(index[a], a ^ b, point[a], value[a], point[b], value[b]);
          };
          const auto mid = [&](int a, int b) {
            return Eigen::Vector3d(0.5 * (point[a] + point[b]));
          };
          if (ni == 1 || no == 1) {
            const bool single_inside = ni == 1;
            const int apex = single_inside ? inside[0] : outside[0];
            const std::array<int, 4>& o = single_inside ? outside : inside;
            builder.Triangle(edge(apex, o[0]), edge(apex, o[1]), edge(apex, o[2]), mid(apex, o[0]),
                             mid(apex, o[1]), mid(apex, o[2]), towards_positive);
          } else {  // two and two: the quad i0o0, i0o1, i1o1, i1o0
            const int i0 = inside[0], i1 = inside[1], o0 = outside[0], o1 = outside[1];
            const std::uint32_t a = edge(i0, o0), b = edge(i0, o1), c = edge(i1, o1),
                                d = edge(i1, o0);
            builder.Triangle(a, b, c, mid(i0, o0), mid(i0, o1), mid(i1, o1), towards_positive);
            builder.Triangle(a, c, d, mid(i0, o0), mid(i1, o1), mid(i1, o0), towards_positive);
          }
        }
      }
    }
  }
  return mesh;
}

SurfaceRegion ChooseSurfaceRegion(const Eigen::Ref<const Eigen::Matrix3Xd>& points, double radius,
                                  const SurfaceRegionOptions& options) {
  CheckPositive(radius, "ChooseSurfaceRegion: radius");
  CheckPositive(options.cell_fraction_of_radius,
                "ChooseSurfaceRegion: options.cell_fraction_of_radius");
  if (!std::isfinite(options.padding_in_radii) || options.padding_in_radii < 0.0) {
    throw std::invalid_argument(
        "ChooseSurfaceRegion: options.padding_in_radii must be finite and >= 0, is " +
        std::to_string(options.padding_in_radii));
  }
  if (options.max_cells < 1) {
    throw std::invalid_argument("ChooseSurfaceRegion: options.max_cells must be >= 1, is " +
                                std::to_string(options.max_cells));
  }
  SurfaceRegion region;
  region.cell_size = options.cell_fraction_of_radius * radius;
  if (points.cols() == 0) return region;
  const Eigen::Vector3d pad = Eigen::Vector3d::Constant(options.padding_in_radii * radius);
  region.box =
      Eigen::AlignedBox3d(points.rowwise().minCoeff() - pad, points.rowwise().maxCoeff() + pad);
  const Eigen::Array3d size = region.box.sizes().array();
  const auto cells_of = [&size](double cell) { return (size / cell).ceil().max(1.0).prod(); };
  if (cells_of(region.cell_size) > static_cast<double>(options.max_cells)) {
    // The cell with volume / max_cells, then grown until the rounded-up count fits.
    double cell = std::cbrt(size.prod() / static_cast<double>(options.max_cells));
    cell = std::max(cell, region.cell_size);
    while (cells_of(cell) > static_cast<double>(options.max_cells)) cell *= 1.05;
    region.cell_size = cell;
  }
  return region;
}

SurfaceRegion ChooseSurfaceRegion(const constraints::ImplicitField& field,
                                  const SurfaceRegionOptions& options) {
  const constraints::FrameMotion& m = field.frame_motion();
  const Eigen::Matrix3Xd world = (m.rotation * field.cloud().positions()).colwise() + m.translation;
  return ChooseSurfaceRegion(world, field.radius(), options);
}

}  // namespace dac::visualization
