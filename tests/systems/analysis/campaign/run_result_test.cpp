// RunResult::Encode / Decode: an exact round trip (doubles bit for bit, NaN and infinities),
// one line, and precise errors for malformed text.
#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "dac/systems/analysis/campaign/engine.h"

namespace dac::campaign {
namespace {

rc::Gen<double> AnyDouble() {
  return rc::gen::oneOf(rc::gen::map(rc::gen::arbitrary<std::uint64_t>(),
                                     [](std::uint64_t bits) {
                                       double x;
                                       std::memcpy(&x, &bits, sizeof x);
                                       return x;  // every bit pattern, NaNs included
                                     }),
                        rc::gen::arbitrary<double>(),
                        rc::gen::element(0.0, -0.0, std::numeric_limits<double>::infinity(),
                                         -std::numeric_limits<double>::infinity(),
                                         std::numeric_limits<double>::denorm_min(), 0.1));
}

RC_GTEST_PROP(CampaignRunResult, EncodeDecodeRoundTripsExactly, ()) {
  RunResult r;
  r.index = *rc::gen::arbitrary<std::size_t>();
  r.ok = *rc::gen::arbitrary<bool>();
  r.error = *rc::gen::container<std::string>(rc::gen::inRange<char>(1, 127));  // any ASCII
  r.values = *rc::gen::container<std::vector<double>>(AnyDouble());
  r.wall_time_s = *AnyDouble();
  const std::string line = r.Encode();
  RC_ASSERT(line.find('\n') == std::string::npos);
  const RunResult back = RunResult::Decode(line);
  RC_ASSERT(back.SameAs(r));
  for (std::size_t i = 0; i < r.values.size(); ++i) {
    if (!std::isnan(r.values[i])) {
      RC_ASSERT(std::memcmp(&back.values[i], &r.values[i], sizeof(double)) == 0);
    }
  }
}

TEST(CampaignRunResult, AsciiErrorTextSurvivesUnchanged) {
  const RunResult r{.index = 3,
                    .ok = false,
                    .error = "Simulator: \"robot\" went \\ NaN\n",
                    .values = {std::nan(""), 1.5},
                    .wall_time_s = 0.25};
  const RunResult back = RunResult::Decode(r.Encode());
  EXPECT_TRUE(back.SameAs(r));
  EXPECT_EQ(back.error, r.error);
}

TEST(CampaignRunResult, MalformedTextIsNamed) {
  for (const auto& [text, words] : std::vector<std::pair<std::string, std::string>>{
           {"{\"index\": 1", "not valid JSON"},
           {"[1]", "JSON object"},
           {R"({"ok": true, "error": "", "values": [], "wall_time_s": 0})", "'index'"},
           {R"({"index": -1, "ok": true, "error": "", "values": [], "wall_time_s": 0})", "'index'"},
           {R"({"index": 1, "ok": true, "error": "", "values": ["big"], "wall_time_s": 0})",
            "values[0]"}}) {
    try {
      RunResult::Decode(text);
      ADD_FAILURE() << text;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace dac::campaign
