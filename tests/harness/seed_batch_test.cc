#include "harness/seed_batch.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace murk {
namespace {

namespace fs = std::filesystem;

TEST(SeedList, TakesRangesAndListsAndRefusesAnythingElse) {
  EXPECT_EQ(ParseSeedList("1-5"), (std::vector<std::uint64_t>{1, 2, 3, 4, 5}));
  EXPECT_EQ(ParseSeedList("7"), (std::vector<std::uint64_t>{7}));
  EXPECT_EQ(ParseSeedList("3,1,10-11"), (std::vector<std::uint64_t>{3, 1, 10, 11}));
  for (const char* bad : {"", "5-1", "1,,2", "x", "1-", "-3", "1,1", "1-3,2", "2 ", "0-1000"})
    EXPECT_THROW(ParseSeedList(bad), ConfigError) << "'" << bad << "'";
}

SeedRun Flight(std::uint64_t seed, double drift, double nees, bool diverged = false, const char* status = "ok") {
  SeedRun r;
  r.seed = seed;
  r.metrics.status = status;
  EstimatorMetrics e;
  e.drift_percent = drift;
  e.ate_rmse_m = drift / 10.0;
  e.nees_position_mean = nees;
  e.diverged = diverged;
  r.metrics.estimator = e;
  return r;
}

TEST(SeedSummary, MedianDriftAndAverageNeesOverTheRunsThatEnded) {
  const SeedSummary s = SummarizeSeeds({Flight(1, 0.3, 0.7), Flight(2, 0.2, 3.2, true), Flight(3, 0.33, 1.7),
                                        Flight(4, 9.0, 50.0, false, "error: the world did not load"),
                                        Flight(5, 0.23, 4.9), Flight(6, 0.31, 2.6)});
  EXPECT_EQ(s.runs, 6);
  EXPECT_EQ(s.failed_runs, 1);
  EXPECT_EQ(s.diverged_runs, 1);
  ASSERT_TRUE(s.drift_percent_median && s.nees_position_average);
  EXPECT_DOUBLE_EQ(*s.drift_percent_median, 0.3);  // of 0.2, 0.23, 0.3, 0.31, 0.33
  EXPECT_DOUBLE_EQ(*s.drift_percent_max, 0.33);
  EXPECT_DOUBLE_EQ(*s.ate_rmse_m_median, 0.03);
  EXPECT_NEAR(*s.nees_position_average, (0.7 + 3.2 + 1.7 + 4.9 + 2.6) / 5.0, 1e-12);

  SeedRun no_filter;
  no_filter.seed = 1;
  const SeedSummary none = SummarizeSeeds({no_filter});
  EXPECT_FALSE(none.drift_percent_median.has_value());
  EXPECT_TRUE(none.ToJson()["nees_position_average"].is_null());
}

TEST(SeedBatch, RunsEverySeedIntoItsFolderAndWritesTheSummary) {
  const std::string hover = std::string(MURK_SOURCE_DIR) + "/scenarios/hover.yaml";
  const fs::path dir = fs::temp_directory_path() / "murk_seed_batch_test";
  fs::remove_all(dir);
  const std::vector<SeedRun> runs = RunSeeds(hover, {"duration_s=4"}, {2, 5}, dir.string());
  ASSERT_EQ(runs.size(), 2u);
  EXPECT_EQ(runs[0].seed, 2u);
  EXPECT_EQ(runs[1].metrics.status, "ok");
  for (const char* seed : {"seed-2", "seed-5"}) EXPECT_TRUE(fs::exists(dir / seed / "metrics.json")) << seed;
  std::ifstream in(dir / "seeds.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["scenario"], "hover");
  ASSERT_EQ(j["seeds"].size(), 2u);
  EXPECT_EQ(j["seeds"][1]["seed"], 5);
  EXPECT_EQ(j["summary"]["runs"], 2);
  // Each run had its own seed: the configuration it wrote says so.
  std::ifstream config(dir / "seed-5" / "config.yaml");
  const std::string text((std::istreambuf_iterator<char>(config)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("seed: 5"), std::string::npos);

  EXPECT_THROW(RunSeeds(hover, {}, {1}, dir.string()), ConfigError) << "an existing folder is not overwritten";
  fs::remove_all(dir);
  EXPECT_THROW(RunSeeds(hover, {"no_such_key=1"}, {1, 2}, dir.string()), ConfigError);
  EXPECT_FALSE(fs::exists(dir)) << "a bad override fails before anything is written";
  for (const auto& entry : fs::directory_iterator(fs::temp_directory_path()))
    EXPECT_EQ(entry.path().filename().string().rfind("murk_seed_batch_test.partial", 0), std::string::npos);
}

}  // namespace
}  // namespace murk
