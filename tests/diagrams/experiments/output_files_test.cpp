// WriteDiagram / WriteDiagramInBackground: the DOT text and its picture (Debian's graphviz), drawn
// again only when the diagram changed or the picture is gone or older than its text.
#include "dac/diagrams/experiments/output_files.h"

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "dac/systems/framework/diagram_builder.h"
#include "dac/systems/primitives/constant_vector_source.h"
#include "dac/systems/primitives/gain.h"

namespace dac::experiments {
namespace {

namespace fs = std::filesystem;

std::unique_ptr<systems::Diagram> Chain(int gains) {
  systems::DiagramBuilder b;
  auto* source = b.AddNamedSystem<systems::ConstantVectorSource>("source", Eigen::Vector2d(1, 2));
  const systems::OutputPortOf<Eigen::VectorXd>* last = &source->get_output_port();
  for (int i = 0; i < gains; ++i) {
    auto* gain = b.AddNamedSystem<systems::Gain>("gain" + std::to_string(i), 2.0, 2);
    b.Connect(*last, gain->get_input_port());
    last = &gain->get_output_port();
  }
  return b.Build("chain");
}

fs::path FreshDir() {
  const fs::path dir = fs::temp_directory_path() / "dac_output_files_test";
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

TEST(WriteDiagram, DrawsThePictureOnlyWhenTheDiagramChanged) {
  const fs::path dir = FreshDir();
  const auto one = Chain(1), two = Chain(2);
  const DiagramFiles files = WriteDiagramInBackground(*one, dir, "d").get();
  ASSERT_TRUE(fs::is_regular_file(files.png));
  EXPECT_GT(fs::file_size(files.png), 0u);
  // Mark the picture (an earlier time, still newer than its text): kept while nothing changed.
  const auto marked = fs::last_write_time(files.dot) + std::chrono::seconds(1);
  fs::last_write_time(files.png, marked);
  WriteDiagramInBackground(*one, dir, "d").get();
  WriteDiagram(*one, dir, "d");
  EXPECT_EQ(fs::last_write_time(files.png), marked) << "dot ran again for the same diagram";
  // Another diagram: drawn again, its text written.
  WriteDiagramInBackground(*two, dir, "d").get();
  EXPECT_NE(fs::last_write_time(files.png), marked);
  std::ifstream in(files.dot);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("gain1"), std::string::npos);
  // The picture gone, or older than its text: drawn again.
  fs::remove(files.png);
  WriteDiagram(*two, dir, "d");
  EXPECT_TRUE(fs::is_regular_file(files.png));
  fs::last_write_time(files.png, fs::last_write_time(files.dot) - std::chrono::seconds(10));
  const auto old = fs::last_write_time(files.png);
  WriteDiagram(*two, dir, "d");
  EXPECT_NE(fs::last_write_time(files.png), old);
}

}  // namespace
}  // namespace dac::experiments
