#include "engine/run/progress.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>

namespace asbuilt {
namespace {

std::string ReadAll(std::FILE* file) {
  std::rewind(file);
  std::string out;
  char buffer[4096];
  while (std::size_t n = std::fread(buffer, 1, sizeof buffer, file))
    out.append(buffer, n);
  return out;
}

TEST(ProgressReporter, JsonModePrintsParseableLinesWithFinalState) {
  std::FILE* out = std::tmpfile();
  {
    ProgressReporter progress("ingest", 10, "tiles", ProgressMode::kJson, out, "points",
                              std::chrono::milliseconds(1));
    for (int i = 0; i < 10; ++i) {
      progress.Advance(1, 1000);
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    progress.Finish();
  }
  std::istringstream lines(ReadAll(out));
  std::fclose(out);
  std::string line, last;
  int count = 0;
  while (std::getline(lines, line)) {
    const auto json = nlohmann::json::parse(line);  // throws, failing the test, if malformed
    EXPECT_EQ(json["task"], "ingest");
    EXPECT_EQ(json["total"], 10);
    last = line;
    ++count;
  }
  EXPECT_GE(count, 2);
  const auto final_state = nlohmann::json::parse(last);
  EXPECT_EQ(final_state["done"], 10);
  EXPECT_EQ(final_state["finished"], true);
  EXPECT_GT(final_state["rate"].get<double>(), 0.0);
  EXPECT_EQ(final_state["rate_unit"], "points");
}

TEST(ProgressReporter, AutoModeIsQuietWhenNotATerminal) {
  std::FILE* out = std::tmpfile();  // a file is not a terminal
  ProgressReporter progress("mesh", 5, "tiles", ProgressMode::kAuto, out);
  EXPECT_FALSE(progress.enabled());
  progress.Advance(5);
  progress.Finish();
  EXPECT_EQ(ReadAll(out), "");
  std::fclose(out);
}

TEST(ProgressReporter, BarShowsPercentRateAndEta) {
  std::FILE* out = std::tmpfile();
  ProgressReporter progress("smooth", 4, "tiles", ProgressMode::kBar, out, "",
                            std::chrono::milliseconds(1));
  progress.Advance(1);
  std::this_thread::sleep_for(std::chrono::milliseconds(5));
  progress.Advance(1);
  const std::string midway = ReadAll(out);
  EXPECT_NE(midway.find("smooth ["), std::string::npos) << midway;
  EXPECT_NE(midway.find("2/4 tiles"), std::string::npos) << midway;
  EXPECT_NE(midway.find("ETA"), std::string::npos) << midway;
  progress.Advance(2);
  progress.Finish();
  const std::string final_text = ReadAll(out);
  EXPECT_NE(final_text.find("100%"), std::string::npos);
  EXPECT_EQ(final_text.back(), '\n');
  std::fclose(out);
}

TEST(ProgressReporter, ConcurrentAdvancesAreAllCounted) {
  ProgressReporter progress("x", 0, "tiles", ProgressMode::kNone);
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&] {
      for (int i = 0; i < 10000; ++i)
        progress.Advance(1);
    });
  for (auto& thread : threads)
    thread.join();
  EXPECT_EQ(progress.done(), 40000u);
}

TEST(ProgressMode, ParsesTheFourModes) {
  EXPECT_EQ(*ParseProgressMode("json"), ProgressMode::kJson);
  EXPECT_EQ(*ParseProgressMode("none"), ProgressMode::kNone);
  EXPECT_EQ(ParseProgressMode("loud").status().code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace asbuilt
