// Journal: append-only lines, resume reads them, a torn last line is ignored and cut off, an
// existing journal without resume is refused by name, another campaign's journal is refused.
#include "dac/systems/analysis/campaign/journal.h"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "examples/example_process.h"

namespace dac::campaign {
namespace {

std::string Read(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

const nlohmann::json kHeader = {{"campaign", "a"}, {"runs", 10}};

TEST(CampaignJournal, ResumeReadsFinishedRunsAndCutsATornLastLine) {
  const auto dir = experiments::testing::OutputDir("campaign_journal_torn");
  const auto path = dir / "a.journal";
  {
    Journal j(path, kHeader, Journal::Mode::kCreate);
    j.Append(RunResult::Ok(4, {1.5}));
    j.Append(RunResult::Failed(1, "diverged", 1));
  }
  const std::string whole = Read(path);
  {
    std::ofstream torn(path, std::ios::app);
    torn << R"({"index": 7, "ok": tr)";  // killed mid-line
  }
  {
    Journal j(path, kHeader, Journal::Mode::kResume);
    EXPECT_TRUE(j.had_torn_line());
    ASSERT_EQ(j.finished().size(), 2u);
    EXPECT_EQ(j.finished()[0].index, 4u);
    EXPECT_EQ(j.finished()[1].error, "diverged");
    EXPECT_EQ(Read(path), whole);  // the torn tail is gone
    j.Append(RunResult::Ok(7));
  }
  Journal again(path, kHeader, Journal::Mode::kResume);
  EXPECT_FALSE(again.had_torn_line());
  EXPECT_EQ(again.finished().size(), 3u);
}

TEST(CampaignJournal, ExistingJournalWithoutResumeIsAnErrorNamingIt) {
  const auto dir = experiments::testing::OutputDir("campaign_journal_exists");
  const auto path = dir / "a.journal";
  { Journal j(path, kHeader, Journal::Mode::kCreate); }
  try {
    Journal j(path, kHeader, Journal::Mode::kCreate);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("--resume"), std::string::npos) << e.what();
  }
  Journal over(path, kHeader, Journal::Mode::kOverwrite);
  EXPECT_TRUE(over.finished().empty());
}

TEST(CampaignJournal, AnotherCampaignsJournalAndABadLineAreRefused) {
  const auto dir = experiments::testing::OutputDir("campaign_journal_other");
  const auto path = dir / "a.journal";
  {
    Journal j(path, kHeader, Journal::Mode::kCreate);
    j.Append(RunResult::Ok(0));
  }
  EXPECT_THROW(Journal(path, nlohmann::json{{"campaign", "b"}}, Journal::Mode::kResume),
               std::runtime_error);
  {
    std::ofstream bad(path, std::ios::app);
    bad << "garbage\n" << RunResult::Ok(1).Encode() << "\n";
  }
  try {
    Journal j(path, kHeader, Journal::Mode::kResume);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("line 3"), std::string::npos) << e.what();
  }
}

TEST(CampaignJournal, TornHeaderStartsAfresh) {
  const auto dir = experiments::testing::OutputDir("campaign_journal_torn_header");
  const auto path = dir / "a.journal";
  { std::ofstream(path) << "{\"camp"; }
  Journal j(path, kHeader, Journal::Mode::kResume);
  EXPECT_TRUE(j.finished().empty());
  EXPECT_EQ(Read(path), kHeader.dump() + "\n");
}

}  // namespace
}  // namespace dac::campaign
