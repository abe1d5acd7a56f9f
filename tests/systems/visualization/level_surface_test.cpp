// ExtractLevelSurface and ChooseSurfaceRegion: vertices on the level set, closed and
// consistently wound meshes, the topology of a blob, the winding towards increasing f.
#include "dac/systems/visualization/level_surface.h"

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <utility>

#include "dac/systems/constraints/point_cloud.h"

namespace dac::visualization {
namespace {

using constraints::ImplicitField;
using constraints::ImplicitFieldOptions;
using constraints::PointCloud;

Eigen::Vector3d VertexOf(const SurfaceMesh& mesh, std::uint32_t i) {
  return {mesh.vertices[3 * i], mesh.vertices[3 * i + 1], mesh.vertices[3 * i + 2]};
}

// Every directed edge once and its reverse once: closed, and every pair of neighbouring
// triangles wound the same way. Returns the number of undirected edges (−1 if not).
long ClosedAndConsistent(const SurfaceMesh& mesh) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> directed;
  for (std::size_t t = 0; t < mesh.num_triangles(); ++t) {
    for (int e = 0; e < 3; ++e) {
      ++directed[{mesh.indices[3 * t + e], mesh.indices[3 * t + (e + 1) % 3]}];
    }
  }
  for (const auto& [edge, count] : directed) {
    if (count != 1) return -1;
    auto reverse = directed.find({edge.second, edge.first});
    if (reverse == directed.end() || reverse->second != 1) return -1;
  }
  return static_cast<long>(directed.size() / 2);
}

long EulerCharacteristic(const SurfaceMesh& mesh) {
  const long edges = ClosedAndConsistent(mesh);
  return static_cast<long>(mesh.num_vertices()) - edges + static_cast<long>(mesh.num_triangles());
}

ImplicitField FieldOf(const std::vector<Eigen::Vector3d>& points) {
  return ImplicitField(PointCloud::FromPoints(points), ImplicitFieldOptions{});
}

// max |ψ′| on [0, R] (sampled finely, with a margin).
double MaxKernelSlope(const ImplicitField& field) {
  double m = 0.0;
  for (int i = 0; i <= 10000; ++i) {
    m = std::max(m, std::abs(field.kernel().FirstDerivative(field.radius() * i / 10000.0)));
  }
  return 1.01 * m;
}

TEST(LevelSurface, OnePointGivesTheSphereOfRadiusRminWoundOutwards) {
  const Eigen::Vector3d centre(0.01, -0.02, 0.03);
  const ImplicitField field = FieldOf({centre});
  const double r_min = field.options().r_min;
  const SurfaceRegion region = ChooseSurfaceRegion(field, {.cell_fraction_of_radius = 0.05});
  const SurfaceMesh mesh =
      ExtractLevelSurface(field, region.box, region.cell_size, kConstraintSurfaceLevel);
  ASSERT_GT(mesh.num_triangles(), 100u);
  for (std::uint32_t i = 0; i < mesh.num_vertices(); ++i) {
    EXPECT_NEAR((VertexOf(mesh, i) - centre).norm(), r_min, 0.02 * r_min);  // f = 0 ⇔ r = r_min
  }
  EXPECT_EQ(EulerCharacteristic(mesh), 2);
  int outward = 0, inward = 0;
  for (std::size_t t = 0; t < mesh.num_triangles(); ++t) {
    const Eigen::Vector3d a = VertexOf(mesh, mesh.indices[3 * t]);
    const Eigen::Vector3d b = VertexOf(mesh, mesh.indices[3 * t + 1]);
    const Eigen::Vector3d c = VertexOf(mesh, mesh.indices[3 * t + 2]);
    const Eigen::Vector3d n = (b - a).cross(c - a);
    if (n.norm() < 1e-15) continue;  // degenerate (a vertex at a grid corner)
    ((a + b + c) / 3 - centre).dot(n) > 0 ? ++outward : ++inward;
  }
  EXPECT_EQ(inward, 0) << "normals point towards increasing f (away from the point)";
  EXPECT_GT(outward, 100);
}

TEST(LevelSurface, AFieldInAMovedFrameGivesItsSurfaceInTheWorld) {
  // The point stored at the origin of a frame rotated and moved to `centre`: the surface is the
  // sphere of radius r_min around the point's place in the world (the corners are in the world).
  ImplicitField field = FieldOf({Eigen::Vector3d::Zero()});
  const Eigen::Vector3d centre(0.01, -0.02, 0.03);
  constraints::FrameMotion motion;
  motion.rotation =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  motion.translation = centre;
  field.SetFrameMotion(motion);
  const double r_min = field.options().r_min;
  const Eigen::AlignedBox3d box(centre.array() - field.radius(), centre.array() + field.radius());
  const SurfaceMesh mesh =
      ExtractLevelSurface(field, box, 0.05 * field.radius(), kConstraintSurfaceLevel);
  ASSERT_GT(mesh.num_triangles(), 100u);
  for (std::uint32_t i = 0; i < mesh.num_vertices(); ++i) {
    EXPECT_NEAR((VertexOf(mesh, i) - centre).norm(), r_min, 0.02 * r_min);
  }
  EXPECT_EQ(EulerCharacteristic(mesh), 2);
}

TEST(LevelSurface, EmptyCloudGivesAnEmptyMesh) {
  const ImplicitField field;
  const Eigen::AlignedBox3d box(Eigen::Vector3d::Constant(-0.01), Eigen::Vector3d::Constant(0.01));
  EXPECT_TRUE(ExtractLevelSurface(field, box, 0.001, 0.0).empty());
  EXPECT_TRUE(ChooseSurfaceRegion(field).box.isEmpty());
}

TEST(LevelSurface, BadArgumentsAreNamed) {
  const ImplicitField field = FieldOf({Eigen::Vector3d::Zero()});
  const Eigen::AlignedBox3d box(Eigen::Vector3d::Constant(-0.01), Eigen::Vector3d::Constant(0.01));
  EXPECT_THROW(
      {
        try {
          ExtractLevelSurface(field, box, 0.0, 0.0);
        } catch (const std::invalid_argument& e) {
          EXPECT_NE(std::string(e.what()).find("cell_size"), std::string::npos) << e.what();
          throw;
        }
      },
      std::invalid_argument);
  EXPECT_THROW(ExtractLevelSurface(field, Eigen::AlignedBox3d(), 0.001, 0.0),
               std::invalid_argument);
  EXPECT_THROW(ExtractLevelSurface(field, box, 0.001, std::nan("")), std::invalid_argument);
  EXPECT_THROW(ChooseSurfaceRegion(field, {.max_cells = 0}), std::invalid_argument);
}

TEST(LevelSurface, RegionIsPaddedAndCappedInCells) {
  const ImplicitField field = FieldOf({Eigen::Vector3d::Zero(), Eigen::Vector3d(0.1, 0.05, 0.0)});
  const double R = field.radius();
  const SurfaceRegion fine = ChooseSurfaceRegion(field, {.max_cells = 1'000'000'000});
  EXPECT_TRUE(fine.box.min().isApprox(Eigen::Vector3d(-R, -R, -R)));
  EXPECT_TRUE(fine.box.max().isApprox(Eigen::Vector3d(0.1 + R, 0.05 + R, R)));
  EXPECT_DOUBLE_EQ(fine.cell_size, R / 3);
  const SurfaceRegion capped = ChooseSurfaceRegion(field, {.max_cells = 1000});
  const Eigen::Array3d cells = (capped.box.sizes().array() / capped.cell_size).ceil();
  EXPECT_LE(cells.prod(), 1000);
  EXPECT_GT(capped.cell_size, fine.cell_size);
}

// Random clouds of 1–12 points in a 3 cm box.
rc::Gen<std::vector<Eigen::Vector3d>> GenCloud(double half_width) {
  const auto coordinate = rc::gen::map(rc::gen::inRange(-1000, 1001),
                                       [half_width](int i) { return half_width * i / 1000.0; });
  const auto point =
      rc::gen::map(rc::gen::tuple(coordinate, coordinate, coordinate),
                   [](const std::tuple<double, double, double>& p) {
                     return Eigen::Vector3d(std::get<0>(p), std::get<1>(p), std::get<2>(p));
                   });
  return rc::gen::resize(
      12, rc::gen::nonEmpty(rc::gen::container<std::vector<Eigen::Vector3d>>(point)));
}

// A vertex lies on a grid edge (length ≤ √3 h) across which f − level changes sign, so a root is
// within √3 h of it; on that ball |∇f| ≤ K·max|ψ′| with K the points within R + √3 h.
RC_GTEST_PROP(LevelSurface, VerticesAreOnTheLevelSetToTheCellSize, ()) {
  const std::vector<Eigen::Vector3d> points = *GenCloud(0.015);
  const double level =
      *rc::gen::element(0.0, -0.2 * ImplicitField().threshold(), 0.5 * ImplicitField().threshold());
  const ImplicitField field = FieldOf(points);
  const SurfaceRegion region = ChooseSurfaceRegion(field);
  const SurfaceMesh mesh = ExtractLevelSurface(field, region.box, region.cell_size, level);
  RC_ASSERT(!mesh.empty());
  const double reach = std::sqrt(3.0) * region.cell_size;
  const double slope = MaxKernelSlope(field);
  for (std::uint32_t i = 0; i < mesh.num_vertices(); ++i) {
    const Eigen::Vector3d v = VertexOf(mesh, i);
    int near = 0;
    for (const auto& p : points) near += (p - v).norm() < field.radius() + reach ? 1 : 0;
    RC_ASSERT(std::abs(field.Value(v) - level) <= reach * near * slope);
  }
}

RC_GTEST_PROP(LevelSurface, SurfaceIsClosedAndConsistentlyWound, ()) {
  const ImplicitField field = FieldOf(*GenCloud(0.015));
  const SurfaceRegion region = ChooseSurfaceRegion(field);
  const SurfaceMesh mesh = ExtractLevelSurface(field, region.box, region.cell_size, 0.0);
  RC_ASSERT(!mesh.empty());
  RC_ASSERT(ClosedAndConsistent(mesh) > 0);
}

// Points within 1.5 mm of the centre (r_min = 2.5 mm): one blob around it, a sphere's topology.
RC_GTEST_PROP(LevelSurface, BlobHasEulerCharacteristicTwo, ()) {
  const ImplicitField field = FieldOf(*GenCloud(0.0015 / std::sqrt(3.0)));
  const SurfaceRegion region = ChooseSurfaceRegion(field);
  const SurfaceMesh mesh = ExtractLevelSurface(field, region.box, region.cell_size, 0.0);
  RC_ASSERT(EulerCharacteristic(mesh) == 2L);
}

}  // namespace
}  // namespace dac::visualization
