#pragma once
/// ExtractLevelSurface — a triangle mesh of the level set {x : f(x) = level} of an implicit
/// field over a box, for display: marching tetrahedra on a regular grid.
///
/// Which level is the constraint's surface: the Implicit Function task drives the tool point to
/// f = 0 (ẍ_ref = ẍ_IF^des − Kp f + Kd (ẋ_IF^des − ẋ_IF), eq. (15); −Kp f − Kd ẋ_IF, eq. (17)),
/// and f(x) = T − Σᵢ ψ(‖x − xᵢ‖) with T = ψ(r_min) (eqs. (2), (3)): the surface is f = 0, i.e.
/// Σᵢ ψ = T (kConstraintSurfaceLevel). f > 0 outside, f < 0 in the forbidden region.
///
/// Method: f is sampled at the grid's corners (cell edge `cell_size`, the region rounded out to
/// whole cells) by constraints::SampleFieldOnGrid — the terms of ImplicitField::Value (f only),
/// accumulated point by point into the (2R / cell_size + 1)³ corners around each point rather
/// than one index query per corner: O(N (R / cell_size)³) for N points. Each cube is cut into the
/// six Kuhn tetrahedra around its main diagonal (the same diagonal direction in every cube, so
/// neighbouring faces are cut the same way and the surface has no cracks); in each tetrahedron the
/// linear interpolant's zero set is one triangle or a quad (two triangles). Vertices lie on grid
/// edges, linearly interpolated, and are shared between the triangles that meet there (one vertex
/// per grid edge), so a surface inside the region is closed. A corner with f exactly at `level`
/// counts as outside (f ≥ level).
///
/// Winding: counter-clockwise seen from the side of increasing f, i.e. the right-hand normal
/// (v1 − v0) × (v2 − v0) points towards increasing f — out of the forbidden region, away from
/// the cloud.
///
/// Written here (a few hundred lines with the region helper) because no light Debian library
/// extracts isosurfaces: VTK and OpenVDB do, but are far too heavy a dependency for it.

#include <cstddef>
#include <cstdint>
#include <vector>

#include <Eigen/Geometry>

#include "dac/systems/constraints/implicit_field.h"

namespace dac::visualization {

/// f = 0: the surface the Implicit Function task holds the tool on (see the header comment).
inline constexpr double kConstraintSurfaceLevel = 0.0;

struct SurfaceMesh {
  std::vector<double> vertices;        ///< x, y, z, … (m)
  std::vector<std::uint32_t> indices;  ///< i, j, k per triangle (winding: see the header)
  std::size_t num_vertices() const { return vertices.size() / 3; }
  std::size_t num_triangles() const { return indices.size() / 3; }
  bool empty() const { return indices.empty(); }
};

/// The mesh of {f = level} in `region`. An empty cloud gives an empty mesh (f = T everywhere,
/// and no level below T has a surface). Throws std::invalid_argument naming the argument for a
/// cell_size ≤ 0 or not finite, an empty or non-finite region, a non-finite level, or a grid of
/// more than 2³¹ corners.
SurfaceMesh ExtractLevelSurface(const constraints::ImplicitField& field,
                                const Eigen::AlignedBox3d& region, double cell_size, double level);

struct SurfaceRegionOptions {
  /// The cell edge as a fraction of the field's radius R (the metaballs are R wide: R/3 shows
  /// their bumps without too many triangles).
  double cell_fraction_of_radius = 1.0 / 3.0;
  /// The box is the cloud's bounding box grown by padding_in_radii·R on every side: f = T (no
  /// point in reach) on its faces, so the surface inside is closed.
  double padding_in_radii = 1.0;
  /// At most this many cells: a larger box gets a coarser cell.
  std::int64_t max_cells = 250'000;
};

struct SurfaceRegion {
  Eigen::AlignedBox3d box;  ///< empty for an empty cloud
  double cell_size = 0.0;
};

/// The working region and cell of ExtractLevelSurface for `field`: the bounding box of its points
/// in the world (its frame motion applied), padded, with the cell of `options`, enlarged so that
/// the box holds at most options.max_cells cells. Throws std::invalid_argument naming the option
/// for a non-positive or non-finite option.
SurfaceRegion ChooseSurfaceRegion(const constraints::ImplicitField& field,
                                  const SurfaceRegionOptions& options = {});
/// The same from the world positions of the points (3×N) and the radius R.
SurfaceRegion ChooseSurfaceRegion(const Eigen::Ref<const Eigen::Matrix3Xd>& points, double radius,
                                  const SurfaceRegionOptions& options = {});

}  // namespace dac::visualization
