// The HTML report in a real browser (headless chromium): it loads offline,
// requests nothing, logs nothing on the console and shows something. Negative
// controls prove each detector of tests/browser_util.h can fail.

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "browser_util.h"
#include "command_line_util.h"
#include "reports/plots.h"
#include "reports/report_writer.h"

namespace rovio {
namespace {

std::string SmallPng() {
  cv::Mat image(60, 80, CV_8UC3, cv::Scalar(40, 160, 40));
  cv::rectangle(image, cv::Rect(20, 15, 30, 20), cv::Scalar(20, 20, 200), cv::FILLED);
  std::vector<uchar> bytes;
  cv::imencode(".png", image, bytes);
  return std::string(bytes.begin(), bytes.end());
}

ReportDocument BrowserDocument() {
  XyPlot plot;
  plot.title = "range error";
  plot.xlabel = "distance (in)";
  plot.ylabel = "error (in)";
  plot.references.push_back({"paper: 1-2 in", 0.0, 24.0, 1.0, 2.0, "#999999"});
  plot.series.push_back({"flat_floor_down", {6, 12, 18, 24, 30}, {0.3, 0.8, 1.1, 1.9, 2.6}, "linespoints", ""});
  const ReportTable table{.id = "errors",
                          .caption = "Errors per band",
                          .columns = {"band", "mean (in)", "n"},
                          .rows = {{"<2 ft", "0.62", "40"}, {"2-4 ft", "2.10", "38"}},
                          .note = ""};
  const ReportSection section{
      .id = "ranging",
      .title = "Ranging",
      .status = ReportStatus::kWarn,
      .not_measurable = "",
      .paragraphs = {"Distance errors against ground truth."},
      .tables = {table},
      .figures = {{"error-curve", "Error against distance", "points inside the grey band", XyPlotSvg(plot, "error-curve"), ""},
                  {"frame", "A frame", "the target is red", "", SmallPng()}}};
  return ReportDocument{.title = "Accuracy report",
                        .facts = {"dataset: synthetic lab"},
                        .summary = {{"ranging", ReportStatus::kWarn, "0.6 in under 2 ft (paper: 1-2 in)"}},
                        .sections = {section}};
}

// Each test writes its page into a fresh folder and opens it; all skip without chromium.
class ReportBrowser : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!ChromiumAvailable()) GTEST_SKIP() << ChromiumExecutable() << " not found (apt-get install chromium)";
  }

  // Opens `html` (a file), checking that chromium finished and took its screenshot.
  BrowserCheck Open(const std::filesystem::path& html) {
    BrowserCheck check = OpenInHeadlessChromium(html, folder_.path() / "screenshot.png");
    EXPECT_TRUE(check.ran) << check.skip_reason;
    EXPECT_TRUE(check.failure.empty()) << check.failure << "\n" << check.browser_stderr;
    return check;
  }

  BrowserCheck OpenPage(const std::string& html_text) {
    WriteText(folder_.path() / "page.html", html_text);
    return Open(folder_.path() / "page.html");
  }

  ScopedTestFolder folder_{"report_browser_test"};
};

TEST_F(ReportBrowser, ReportOpensOfflineCleanAndNotBlank) {
  if (!GnuplotAvailable()) GTEST_SKIP() << "gnuplot not installed (apt-get install gnuplot-nox)";
  const std::filesystem::path dir = folder_.path() / "report";
  WriteReport(BrowserDocument(), dir.string());
  const BrowserCheck check = Open(dir / "report.html");
  EXPECT_EQ(check.network_requests, 0) << JoinLines(check.requests);
  EXPECT_TRUE(check.console_errors.empty()) << JoinLines(check.console_errors);
  EXPECT_GE(check.non_background_fraction, 0.02) << check.screenshot_path;
}

TEST_F(ReportBrowser, DetectsAnExternalRequest) {
  // example.invalid never resolves; the proxy on 127.0.0.1 sees the request first.
  const BrowserCheck check = OpenPage(
      "<!DOCTYPE html><html><head><meta charset=\"utf-8\"><title>x</title></head>"
      "<body><h1>external</h1><img src=\"http://example.invalid/x.png\"></body></html>");
  EXPECT_GE(check.network_requests, 1) << JoinLines(check.requests);
  bool seen = false;
  for (const std::string& line : check.requests) seen = seen || Contains(line, "http://example.invalid/x.png");
  EXPECT_TRUE(seen) << JoinLines(check.requests);
}

TEST_F(ReportBrowser, DetectsConsoleErrors) {
  const BrowserCheck check = OpenPage(
      "<!DOCTYPE html><html><head><meta charset=\"utf-8\"><title>x</title></head><body><h1>console</h1>"
      "<script>console.error('deliberate failure'); undefined_function();</script></body></html>");
  ASSERT_EQ(check.console_errors.size(), 2u) << check.browser_stderr;
  EXPECT_TRUE(Contains(check.console_errors[0], "\"deliberate failure\""));
  EXPECT_TRUE(Contains(check.console_errors[1], "Uncaught ReferenceError"));
  EXPECT_EQ(check.network_requests, 0) << JoinLines(check.requests);
}

TEST_F(ReportBrowser, DetectsABlankPage) {
  const BrowserCheck check =
      OpenPage("<!DOCTYPE html><html><head><meta charset=\"utf-8\"><title>x</title></head><body></body></html>");
  EXPECT_LT(check.non_background_fraction, 0.02);
}

}  // namespace
}  // namespace rovio
