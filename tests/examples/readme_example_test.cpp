// The README's "A diagram in C++" example, compiled and run, so the README stays true to the
// code: the LWR plant under the hands-on controller over a fixed cloud read from a file. The code
// is the README's own: the build extracts its ```cpp block after <!-- readme-example -->
// (extract_readme_example.cmake) into readme_example_includes.inc (its #include lines) and
// readme_example_body.inc (the rest, compiled as this test's body; an error names README.md's
// line). The README's code leaves `urdf` and `surface_file` to its reader: they are set here.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "readme_example_includes.inc"

namespace {

TEST(ReadmeExample, HandsOnDiagramBuildsAndSimulates) {
  const std::filesystem::path dir = std::filesystem::path(DAC_BINARY_DIR) / "test_outputs/readme";
  std::filesystem::create_directories(dir);
  const std::string surface_file = (dir / "phantom.xyz").string();
  {
    std::ofstream xyz(surface_file);  // a 10 cm patch, 5 mm spacing, 0.3 m below the start
    for (int i = -10; i <= 10; ++i) {
      for (int j = -10; j <= 10; ++j) xyz << -0.56 + 0.005 * i << " " << 0.005 * j << " 0.15\n";
    }
  }
  const std::string urdf = std::string(DAC_SOURCE_DIR) + "/systems/multibody/models/lwr4plus.urdf";
  std::filesystem::remove(dir / "hands_on.dot");
  std::filesystem::current_path(dir);  // the README writes hands_on.dot where it runs

  // ---- the README's code ----
#include "readme_example_body.inc"
  // ---- the README's code ends ----

  // Free mode far from the patch: gravity compensated and posture damped, the arm stays put.
  const auto& context = robot->GetMyContextFromRoot(simulator.get_context());
  EXPECT_LT(robot->GetVelocities(context).norm(), 1e-3);
  EXPECT_EQ(controller->get_mode_output_port().Eval(
                controller->GetMyContextFromRoot(simulator.get_context()))[0],
            0.0);
  EXPECT_GT(std::filesystem::file_size(dir / "hands_on.dot"), 100u);
}

}  // namespace
