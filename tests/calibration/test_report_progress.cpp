// Progress: lines mode prints at every 10% with the best objective; bar mode redraws in place
// and ends with a newline; quiet prints nothing; the best is the minimum ticked; thread safe.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <thread>
#include <vector>

#include "tilth/calibration/progress.hpp"

using namespace tilth::calibration;

namespace {
ProgressOptions with(ProgressMode mode, std::ostream& out) {
  ProgressOptions o;
  o.mode = mode;
  o.out = &out;
  o.line_interval_s = 1e9;  // only the 10% milestones, so the output does not depend on timing
  return o;
}
int count(const std::string& s, const std::string& what) {
  int n = 0;
  for (auto p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
  return n;
}
}  // namespace

TEST(Progress, LinesModePrintsEveryTenPercentWithBestAndCount) {
  std::ostringstream out;
  Progress p(with(ProgressMode::lines, out));
  p.start(50, "fit");
  for (int i = 0; i < 50; ++i) p.tick(100.0 - i);
  p.finish();
  const std::string s = out.str();
  // start line + 10 milestones + final line
  EXPECT_EQ(count(s, "\n"), 12) << s;
  EXPECT_NE(s.find("fit: done 50/50 (100%)  best 51"), std::string::npos) << s;
  EXPECT_NE(s.find("25/50 (50%)"), std::string::npos) << s;
  EXPECT_NE(s.find("ETA"), std::string::npos) << s;
  EXPECT_EQ(s.find('\r'), std::string::npos);
  EXPECT_EQ(p.best(), 51.0);
}

TEST(Progress, BarModeRedrawsInPlaceAndEndsWithANewline) {
  std::ostringstream out;
  ProgressOptions o = with(ProgressMode::bar, out);
  o.bar_width = 10;
  Progress p(o);
  p.start(4, "design");
  for (int i = 0; i < 4; ++i) p.tick(1.0 / (i + 1));
  p.finish();
  const std::string s = out.str();
  EXPECT_GE(count(s, "\r"), 2);
  EXPECT_EQ(count(s, "\n"), 1);
  EXPECT_EQ(s.back(), '\n');
  EXPECT_NE(s.find("[##########] 4/4 (100%)  best 0.25"), std::string::npos) << s;
}

TEST(Progress, QuietPrintsNothingAndAutomaticHonoursQuiet) {
  std::ostringstream out;
  Progress p(with(ProgressMode::quiet, out));
  p.start(3, "x");
  p.tick(1.0);
  p.finish();
  EXPECT_TRUE(out.str().empty());
  ProgressOptions q;
  q.quiet = true;
  EXPECT_EQ(resolve_progress_mode(q), ProgressMode::quiet);
}

TEST(Progress, BestIgnoresNaNAndTicksFromManyThreadsAllCount) {
  std::ostringstream out;
  Progress p(with(ProgressMode::lines, out));
  p.start(4000, "threads");
  std::vector<std::thread> ts;
  for (int t = 0; t < 4; ++t)
    ts.emplace_back([&p, t] {
      for (int i = 0; i < 1000; ++i) p.tick(i == 0 ? std::nan("") : 10.0 + t + i);
    });
  for (auto& t : ts) t.join();
  EXPECT_EQ(p.done(), 4000u);
  EXPECT_EQ(p.best(), 11.0);
  p.finish();
  EXPECT_NE(out.str().find("done 4000/4000"), std::string::npos);
}

TEST(Progress, DurationsReadLikeAClock) {
  EXPECT_EQ(format_duration(0), "0:00");
  EXPECT_EQ(format_duration(62), "1:02");
  EXPECT_EQ(format_duration(3723), "1:02:03");
  EXPECT_EQ(format_duration(std::nan("")), "?");
}
