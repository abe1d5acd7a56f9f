// The package's embedded data files (diagrams/package_data.h): every URI is the source tree's
// file byte for byte, the loaders read a URI as they read the file, and a name that is neither
// is refused naming it (and, for a URI, listing the known ones).
#include "dac/diagrams/package_data.h"

#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "dac/systems/constraints/point_cloud_io.h"

namespace dac::diagrams {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

std::string SourceFile(const std::string& path) {
  std::ifstream in(std::string(DAC_SOURCE_DIR) + "/" + path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

TEST(PackageData, EveryUriIsTheSourceFileByteForByte) {
  const std::pair<const char*, const char*> files[] = {
      {"package://dac/models/lwr4plus.urdf", "systems/multibody/models/lwr4plus.urdf"},
      {"package://dac/models/planar2.urdf", "systems/multibody/models/planar2.urdf"},
      {"package://dac/models/planar3.urdf", "systems/multibody/models/planar3.urdf"},
      {"package://dac/data/wave_template.xyz", "diagrams/data/wave_template.xyz"}};
  EXPECT_EQ(PackageUris().size(), std::size(files));
  for (const auto& [uri, path] : files) {
    EXPECT_TRUE(IsPackageUri(uri));
    EXPECT_EQ(std::string(PackageFile(uri)), SourceFile(path)) << uri;
    EXPECT_EQ(ReadDataFile(uri), SourceFile(path)) << uri;
  }
}

TEST(PackageData, TheLoadersReadAUriAsTheyReadTheFile) {
  const auto from_uri = LoadRobotModel("package://dac/models/planar3.urdf");
  const auto from_file = multibody::RobotModel::FromUrdfFile(
      std::string(DAC_SOURCE_DIR) + "/systems/multibody/models/planar3.urdf");
  EXPECT_EQ(from_uri.num_joints(), from_file.num_joints());
  EXPECT_EQ(from_uri.link_names(), from_file.link_names());
  const auto cloud = LoadPointCloudData("package://dac/data/wave_template.xyz");
  const auto file_cloud =
      constraints::LoadPointCloud(std::string(DAC_SOURCE_DIR) + "/diagrams/data/wave_template.xyz");
  ASSERT_EQ(cloud.size(), file_cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    EXPECT_EQ(cloud.position(i), file_cloud.position(i)) << i;
  }
}

TEST(PackageData, AnUnknownNameIsRefusedNamingItAndTheKnownUris) {
  EXPECT_FALSE(IsPackageUri("models/lwr4plus.urdf"));
  EXPECT_THAT([] { PackageFile("package://dac/models/kuka.urdf"); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  AllOf(HasSubstr("'package://dac/models/kuka.urdf'"),
                        HasSubstr("package://dac/models/lwr4plus.urdf, "),
                        HasSubstr("package://dac/data/wave_template.xyz"))));
  EXPECT_THAT([] { ReadDataFile("/no/such/arm.urdf"); },
              ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("'/no/such/arm.urdf'")));
  EXPECT_THAT([] { LoadPointCloudData("package://dac/models/planar3.urdf"); },
              ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr(".xyz")));
}

}  // namespace
}  // namespace dac::diagrams
