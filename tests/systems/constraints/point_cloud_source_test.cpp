#include "dac/systems/constraints/point_cloud_source.h"

#include <filesystem>
#include <string>

#include <unistd.h>

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include "dac/systems/constraints/metaball_field.h"
#include "dac/systems/constraints/point_cloud_io.h"
#include "dac/systems/framework/diagram_builder.h"
#include "test_clouds.h"

namespace dac::constraints {
namespace {

using systems::DiagramBuilder;

std::filesystem::path TempFile(const std::string& name) {
  return std::filesystem::temp_directory_path() /
         ("dac_point_cloud_source_test_" + std::to_string(::getpid()) + "_" + name);
}

RC_GTEST_PROP(PointCloudSource, OutputsTheGivenCloudAtAnyTime, ()) {
  const PointCloud cloud(testing::GenCloud(0.01, 30));
  const PointCloudSource source(cloud);
  auto context = source.CreateDefaultContext();
  context->SetTime(testing::GenReal(0, 100));
  const auto& out = source.get_cloud_output_port().Eval(*context);
  RC_ASSERT(out.positions() == cloud.positions());
  RC_ASSERT(source.num_input_ports() == 0);
}

TEST(PointCloudSource, LoadsXyzAndPlyFiles) {
  Eigen::Matrix3Xd p(3, 3);
  p << 0.1, 0.2, 0.3, 1.5, -2.5, 3.25, 0, 0, 1e-3;
  const PointCloud cloud(p);
  for (const char* ext : {"a.xyz", "b.ply"}) {
    const auto file = TempFile(ext);
    if (std::string(ext).ends_with(".xyz")) {
      SaveXyz(cloud, file);
    } else {
      SavePly(cloud, file);
    }
    const PointCloudSource source(file);
    auto context = source.CreateDefaultContext();
    const auto& out = source.get_cloud_output_port().Eval(*context);
    EXPECT_LT((out.positions() - p).cwiseAbs().maxCoeff(), 1e-12) << ext;
    std::filesystem::remove(file);
  }
}

TEST(PointCloudSource, MissingFileThrowsNamingIt) {
  const auto file = TempFile("does_not_exist.xyz");
  try {
    PointCloudSource source(file);
    FAIL() << "no exception";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("does_not_exist.xyz"), std::string::npos) << e.what();
  }
}

TEST(PointCloudSource, DependsOnNothingSoTheFieldIsBuiltOnce) {
  DiagramBuilder b;
  auto* source =
      b.AddNamedSystem<PointCloudSource>("source", PointCloud(Eigen::Matrix3Xd::Zero(3, 4)));
  auto* field = b.AddNamedSystem<MetaballField>("field");
  b.Connect(source->get_cloud_output_port(), field->get_cloud_input_port());
  auto diagram = b.Build();
  auto root = diagram->CreateDefaultContext();
  const auto& fctx = field->GetMyContextFromRoot(*root);
  for (int k = 0; k < 10; ++k) {
    root->SetTime(0.5 * k);
    EXPECT_EQ(field->get_field_output_port().Eval(fctx).cloud().size(), 4u);
  }
  EXPECT_EQ(field->num_rebuilds(fctx), 1);
}

}  // namespace
}  // namespace dac::constraints
