// ConfigReader / ConfigWriter / LoadConfigTree: the scenario config files of the examples.
#include "dac/diagrams/experiments/config_io.h"

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <filesystem>
#include <fstream>

namespace dac::experiments {
namespace {

struct Inner {
  double radius = 0.05;
  double r_min = 0.025;
};
struct Demo {
  double duration = 1.0;
  int count = 3;
  bool flag = false;
  std::string name = "a";
  std::string shape = "rectangle";
  Eigen::VectorXd q = Eigen::Vector2d(0.1, 0.2);
  Eigen::Vector3d g = Eigen::Vector3d(0, 0, -9.81);
  Eigen::MatrixXd waypoints = Eigen::MatrixXd::Zero(2, 1);
  Inner field;
  double f_engage = 0.0, f_disengage = 0.1;
};

template <class V>
void Visit(V& v, Demo& d) {
  v.Number("duration", d.duration, Limits::Positive());
  v.Integer("count", d.count, Limits::NonNegative());
  v.Boolean("flag", d.flag);
  v.String("name", d.name);
  v.Choice("shape", d.shape, {"rectangle", "dome"});
  v.Vector("q", d.q, 2);
  v.Vector3("g", d.g);
  v.Matrix("waypoints", d.waypoints, 2);
  v.Section("field", [&](V& s) {
    s.Number("radius", d.field.radius, Limits::Positive());
    s.Number("r_min", d.field.r_min, Limits::Positive());
    s.Check(d.field.r_min < d.field.radius, "r_min", "must be smaller than radius");
  });
  v.Section("controller", [&](V& s) {
    s.Number("f_engage", d.f_engage);
    s.Number("f_disengage", d.f_disengage);
    s.Check(d.f_disengage > d.f_engage, "f_disengage", "must be greater than f_engage");
  });
}

Demo ReadText(const std::string& text, const std::string& format) {
  Demo d;
  ConfigReader::Read(ParseConfigText(text, format, "test." + format), d,
                     [](ConfigReader& r, Demo& x) { Visit(r, x); });
  return d;
}

std::string ErrorOf(const std::string& text, const std::string& format) {
  try {
    ReadText(text, format);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(ConfigReader, ReadsEveryKindOfFieldFromJson) {
  const Demo d = ReadText(R"({"duration": 2.5, "count": 7, "flag": true, "name": "x",
      "shape": "dome", "q": [1, 2], "g": [0, -9.81, 0], "waypoints": [[0, 1], [2, 3], [4, 5]],
      "field": {"radius": 0.1, "r_min": 0.04}})",
                          "json");
  EXPECT_EQ(d.duration, 2.5);
  EXPECT_EQ(d.count, 7);
  EXPECT_TRUE(d.flag);
  EXPECT_EQ(d.name, "x");
  EXPECT_EQ(d.shape, "dome");
  EXPECT_EQ(d.q, Eigen::Vector2d(1, 2));
  EXPECT_EQ(d.g, Eigen::Vector3d(0, -9.81, 0));
  ASSERT_EQ(d.waypoints.cols(), 3);
  EXPECT_EQ(d.waypoints(1, 2), 5.0);
  EXPECT_EQ(d.field.radius, 0.1);
  EXPECT_EQ(d.field.r_min, 0.04);
}

TEST(ConfigReader, ReadsTheSameFromYamlAndKeepsDefaultsOfAbsentKeys) {
  const Demo d =
      ReadText("duration: 2.5\nflag: true\nname: 'x'\nq: [1, 2]\nfield:\n  r_min: 0.01\n", "yaml");
  EXPECT_EQ(d.duration, 2.5);
  EXPECT_TRUE(d.flag);
  EXPECT_EQ(d.name, "x");
  EXPECT_EQ(d.q, Eigen::Vector2d(1, 2));
  EXPECT_EQ(d.field.r_min, 0.01);
  EXPECT_EQ(d.field.radius, 0.05);  // default kept
  EXPECT_EQ(d.count, 3);
}

TEST(ConfigReader, RejectsAnUnknownKeyNamingItsFullPath) {
  const std::string e = ErrorOf(R"({"field": {"radiuss": 0.1}})", "json");
  EXPECT_NE(e.find("'field.radiuss'"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown key"), std::string::npos) << e;
  EXPECT_NE(e.find("radius"), std::string::npos) << e;  // lists the known keys
  const std::string top = ErrorOf("durationn: 1\n", "yaml");
  EXPECT_NE(top.find("'durationn' (line 1)"), std::string::npos) << top;
}

TEST(ConfigReader, RejectsAWrongTypeNamingTheKeyAndBothTypes) {
  std::string e = ErrorOf(R"({"duration": "long"})", "json");
  EXPECT_NE(e.find("'duration'"), std::string::npos) << e;
  EXPECT_NE(e.find("must be a number"), std::string::npos) << e;
  EXPECT_NE(e.find("string"), std::string::npos) << e;
  e = ErrorOf("count: 1.5\n", "yaml");
  EXPECT_NE(e.find("'count'"), std::string::npos) << e;
  EXPECT_NE(e.find("integer"), std::string::npos) << e;
  e = ErrorOf("flag: 1\n", "yaml");
  EXPECT_NE(e.find("'flag'"), std::string::npos) << e;
  e = ErrorOf("field: 3\n", "yaml");
  EXPECT_NE(e.find("'field'"), std::string::npos) << e;
  EXPECT_NE(e.find("map"), std::string::npos) << e;
  e = ErrorOf(R"({"q": [1, 2, 3]})", "json");
  EXPECT_NE(e.find("'q'"), std::string::npos) << e;
  EXPECT_NE(e.find("2 entries"), std::string::npos) << e;
  e = ErrorOf(R"({"waypoints": [[1, 2], [3]]})", "json");
  EXPECT_NE(e.find("'waypoints[1]'"), std::string::npos) << e;
  e = ErrorOf(R"({"shape": "cube"})", "json");
  EXPECT_NE(e.find("'shape'"), std::string::npos) << e;
  EXPECT_NE(e.find("'dome'"), std::string::npos) << e;
}

TEST(ConfigReader, RejectsPhysicallyMeaninglessValuesNamingTheKey) {
  std::string e = ErrorOf("field:\n  radius: -0.01\n", "yaml");
  EXPECT_NE(e.find("'field.radius' (line 2)"), std::string::npos) << e;
  EXPECT_NE(e.find("> 0"), std::string::npos) << e;
  EXPECT_NE(e.find("-0.01"), std::string::npos) << e;
  e = ErrorOf(R"({"duration": 0})", "json");
  EXPECT_NE(e.find("'duration'"), std::string::npos) << e;
  e = ErrorOf(R"({"controller": {"f_engage": 0.2, "f_disengage": 0.1}})", "json");
  EXPECT_NE(e.find("'controller.f_disengage'"), std::string::npos) << e;
  e = ErrorOf(R"({"field": {"r_min": 0.5}})", "json");
  EXPECT_NE(e.find("'field.r_min'"), std::string::npos) << e;
  e = ErrorOf(R"({"q": [1, NaN]})", "json");  // not JSON at all
  EXPECT_NE(e.find("not valid JSON"), std::string::npos) << e;
  e = ErrorOf("q: [1, .nan]\n", "yaml");
  EXPECT_NE(e.find("'q[1]'"), std::string::npos) << e;
}

TEST(ConfigReader, SyntaxErrorsNameTheFileAndLine) {
  const std::string e = ErrorOf("a: [1, 2\nb: 3\n", "yaml");
  EXPECT_NE(e.find("test.yaml"), std::string::npos) << e;
  EXPECT_NE(e.find("line"), std::string::npos) << e;
  const std::string dup = ErrorOf("duration: 1\nduration: 2\n", "yaml");
  EXPECT_NE(dup.find("duplicate"), std::string::npos) << dup;
}

TEST(LoadConfigTree, ReadsByExtensionAndRejectsOthersNamingTheFile) {
  const auto dir = std::filesystem::temp_directory_path() / "dac_config_io_test";
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "c.yml") << "duration: 4\n";
  std::ofstream(dir / "c.txt") << "duration: 4\n";
  Demo d;
  ConfigReader::Read(LoadConfigTree(dir / "c.yml"), d,
                     [](ConfigReader& r, Demo& x) { Visit(r, x); });
  EXPECT_EQ(d.duration, 4.0);
  try {
    LoadConfigTree(dir / "c.txt");
    FAIL() << "no error for .txt";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("c.txt"), std::string::npos) << e.what();
  }
  EXPECT_THROW(LoadConfigTree(dir / "missing.json"), ConfigError);
}

RC_GTEST_PROP(ConfigWriter, WrittenConfigReadsBackEqual, (double duration, int count, bool flag)) {
  RC_PRE(std::isfinite(duration) && duration > 0.0 && count >= 0);
  Demo d;
  d.duration = duration;
  d.count = count;
  d.flag = flag;
  d.q = Eigen::Vector2d(duration, -duration);
  const nlohmann::json j = ConfigWriter::Write(d, [](ConfigWriter& w, Demo& x) { Visit(w, x); });
  const Demo back = ReadText(j.dump(), "json");
  RC_ASSERT(back.duration == d.duration);
  RC_ASSERT(back.count == d.count);
  RC_ASSERT(back.flag == d.flag);
  RC_ASSERT(back.q == d.q);
  RC_ASSERT(back.waypoints == d.waypoints);
}

}  // namespace
}  // namespace dac::experiments
