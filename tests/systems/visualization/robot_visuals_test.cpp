// LoadRobotVisuals on the shipped URDFs and on URDFs written by the test (meshes that load, a
// missing mesh, package:// paths).
#include "dac/systems/visualization/robot_visuals.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <tuple>

#include <unistd.h>

#include "visualization_test_support.h"

namespace dac::visualization {
namespace {

namespace fs = std::filesystem;
using test::ModelPath;

int CountVisuals(const RobotVisuals& visuals) {
  return std::accumulate(
      visuals.links.begin(), visuals.links.end(), 0,
      [](int n, const LinkVisuals& l) { return n + static_cast<int>(l.visuals.size()); });
}

struct Case {
  const char* file;
  int visuals;
};

TEST(RobotVisuals, ShippedModelsHaveVisualsOnEveryLinkInModelOrder) {
  for (const Case& c :
       {Case{"lwr4plus.urdf", 15}, Case{"planar2.urdf", 6}, Case{"planar3.urdf", 8}}) {
    SCOPED_TRACE(c.file);
    const auto model = multibody::RobotModel::FromUrdfFile(ModelPath(c.file));
    const RobotVisuals visuals = LoadRobotVisuals(ModelPath(c.file), model);
    ASSERT_EQ(visuals.links.size(), model.link_names().size());
    for (std::size_t l = 0; l < visuals.links.size(); ++l) {
      EXPECT_EQ(visuals.links[l].name, model.link_names()[l]);
      EXPECT_FALSE(visuals.links[l].visuals.empty()) << visuals.links[l].name;
    }
    EXPECT_EQ(CountVisuals(visuals), c.visuals);
    EXPECT_TRUE(visuals.warnings.empty());
  }
}

TEST(RobotVisuals, LwrLinksAreCylindersOfTheArmsSizeWithTheirMaterial) {
  const auto model = multibody::RobotModel::FromUrdfFile(ModelPath("lwr4plus.urdf"));
  const RobotVisuals visuals = LoadRobotVisuals(ModelPath("lwr4plus.urdf"), model);
  const LinkVisuals& link1 = visuals.links[static_cast<std::size_t>(model.FindLink("link_1"))];
  ASSERT_EQ(link1.visuals.size(), 2u);
  EXPECT_EQ(link1.visuals[0].shape, VisualShape::kSphere);
  const Visual& cylinder = link1.visuals[1];
  EXPECT_EQ(cylinder.shape, VisualShape::kCylinder);
  EXPECT_DOUBLE_EQ(cylinder.radius, 0.06);
  EXPECT_DOUBLE_EQ(cylinder.length, 0.2);
  EXPECT_DOUBLE_EQ(cylinder.origin(2, 3), 0.1);
  EXPECT_TRUE((cylinder.origin.topLeftCorner<3, 3>().isIdentity()));
  EXPECT_TRUE(cylinder.color.isApprox(Eigen::Vector4d(1.0, 0.45, 0.0, 1.0), 1e-6));
}

TEST(RobotVisuals, PlanarCylindersLieAlongTheLinkX) {
  const auto model = multibody::RobotModel::FromUrdfFile(ModelPath("planar2.urdf"));
  const RobotVisuals visuals = LoadRobotVisuals(ModelPath("planar2.urdf"), model);
  const Visual& v = visuals.links[static_cast<std::size_t>(model.FindLink("link_1"))].visuals[1];
  ASSERT_EQ(v.shape, VisualShape::kCylinder);
  // The cylinder's axis (its frame's z) is the link's x.
  EXPECT_TRUE((v.origin.block<3, 1>(0, 2).isApprox(Eigen::Vector3d::UnitX(), 1e-9)));
  EXPECT_DOUBLE_EQ(v.length, 0.5);
}

class TempDir {
 public:
  TempDir() : path_(fs::temp_directory_path() / ("dac_visuals_" + std::to_string(::getpid()))) {
    fs::create_directories(path_ / "meshes");
  }
  ~TempDir() { fs::remove_all(path_); }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

void Write(const fs::path& file, const std::string& text) {
  std::ofstream out(file);
  out << text;
}

std::string OneLinkUrdf(const std::string& geometry) {
  return R"(<?xml version="1.0"?>
<robot name="one">
  <link name="base"/>
  <joint name="j" type="revolute">
    <parent link="base"/><child link="arm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <link name="arm">
    <inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>
    <visual><geometry>)" +
         geometry +
         R"(</geometry><material name="m"><color rgba="0.1 0.2 0.3 0.4"/></material></visual>
  </link>
  <joint name="tip" type="fixed">
    <parent link="arm"/><child link="tip"/><origin xyz="0.3 0.4 0" rpy="0 0 0"/>
  </joint>
  <link name="tip"/>
</robot>
)";
}

// A tetrahedron: 4 vertices, 4 faces.
constexpr const char* kTetrahedronObj =
    "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";

// A unit cube as ASCII STL: 12 facets, 8 distinct corners.
std::string CubeStl() {
  const int faces[6][4] = {{0, 1, 3, 2}, {4, 6, 7, 5}, {0, 4, 5, 1},
                           {2, 3, 7, 6}, {0, 2, 6, 4}, {1, 5, 7, 3}};
  const auto corner = [](int c) {
    return std::to_string(c & 1) + " " + std::to_string((c >> 1) & 1) + " " +
           std::to_string((c >> 2) & 1);
  };
  std::string s = "solid cube\n";
  for (const auto& f : faces) {
    for (const auto& tri :
         {std::array<int, 3>{f[0], f[1], f[2]}, std::array<int, 3>{f[0], f[2], f[3]}}) {
      s += " facet normal 0 0 0\n  outer loop\n";
      for (int c : tri) s += "   vertex " + corner(c) + "\n";
      s += "  endloop\n endfacet\n";
    }
  }
  return s + "endsolid cube\n";
}

TEST(RobotVisuals, MeshesLoadWithTheirVertexCountAndScale) {
  TempDir dir;
  Write(dir.path() / "meshes" / "tet.obj", kTetrahedronObj);
  Write(dir.path() / "meshes" / "cube.stl", CubeStl());
  for (const auto& [geometry, vertices, triangles] :
       {std::tuple{std::string(R"(<mesh filename="meshes/tet.obj" scale="2 2 2"/>)"), 4u, 4u},
        std::tuple{std::string(
                       R"(<mesh filename="package://robot_pkg/meshes/cube.stl" scale="0.5 1 1"/>)"),
                   8u, 12u}}) {
    SCOPED_TRACE(geometry);
    const fs::path urdf = dir.path() / "one.urdf";
    Write(urdf, OneLinkUrdf(geometry));
    const auto model = multibody::RobotModel::FromUrdfFile(urdf.string());
    const RobotVisuals visuals = LoadRobotVisuals(urdf.string(), model);
    EXPECT_TRUE(visuals.warnings.empty());
    const Visual& v = visuals.links[1].visuals.at(0);
    ASSERT_EQ(v.shape, VisualShape::kMesh);
    EXPECT_EQ(v.vertices.size(), 3 * vertices);
    EXPECT_EQ(v.indices.size(), 3 * triangles);
    for (std::uint32_t i : v.indices) EXPECT_LT(i, vertices);
    const double max_x = *std::max_element(v.vertices.begin(), v.vertices.end());
    EXPECT_DOUBLE_EQ(max_x, vertices == 4 ? 2.0 : 1.0);  // scale applied
    EXPECT_TRUE(v.color.isApprox(Eigen::Vector4d(0.1, 0.2, 0.3, 0.4), 1e-6));
  }
}

TEST(RobotVisuals, MissingOrUnreadableMeshBecomesAPlaceholderAndAWarningNamingTheFile) {
  TempDir dir;
  Write(dir.path() / "meshes" / "garbage.stl", "this is not a mesh");
  for (const std::string name : {"meshes/nowhere.stl", "meshes/garbage.stl"}) {
    SCOPED_TRACE(name);
    const fs::path urdf = dir.path() / "one.urdf";
    Write(urdf, OneLinkUrdf("<mesh filename=\"" + name + "\"/>"));
    const auto model = multibody::RobotModel::FromUrdfFile(urdf.string());
    const RobotVisuals visuals = LoadRobotVisuals(urdf.string(), model);
    ASSERT_EQ(visuals.warnings.size(), 1u);
    EXPECT_NE(visuals.warnings[0].find(name), std::string::npos) << visuals.warnings[0];
    const Visual& v = visuals.links[1].visuals.at(0);
    EXPECT_EQ(v.shape, VisualShape::kPlaceholder);
    EXPECT_TRUE(v.size.isApprox(Eigen::Vector3d::Constant(0.5)));  // the child joint is 0.5 m off
    EXPECT_NE(v.file.find(name), std::string::npos);
    EXPECT_TRUE(v.vertices.empty());
  }
}

TEST(RobotVisuals, BadFilesAreNamed) {
  const auto model = multibody::RobotModel::FromUrdfFile(ModelPath("planar2.urdf"));
  EXPECT_THROW(LoadRobotVisuals("/nonexistent/robot.urdf", model), std::runtime_error);
  // planar3 has link_3, which planar2's file lacks.
  const auto planar3 = multibody::RobotModel::FromUrdfFile(ModelPath("planar3.urdf"));
  try {
    LoadRobotVisuals(ModelPath("planar2.urdf"), planar3);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("link_3"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace dac::visualization
