// reports/: CSV, HTML and Markdown rendering, the SVG post-processing, the
// gnuplot runner and the plots, and WriteReport's files.

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <regex>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "command_line_util.h"
#include "reports/gnuplot.h"
#include "reports/plots.h"
#include "reports/report_document.h"
#include "reports/report_writer.h"

namespace rovio {
namespace {

const double kNaN = std::numeric_limits<double>::quiet_NaN();

// Sets an environment variable for the scope of a test.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const char* value) : name_(name) {
    const char* old = std::getenv(name);
    had_ = old != nullptr;
    if (had_) old_ = old;
    ::setenv(name, value, 1);
  }
  ~ScopedEnv() {
    if (had_) {
      ::setenv(name_.c_str(), old_.c_str(), 1);
    } else {
      ::unsetenv(name_.c_str());
    }
  }

 private:
  std::string name_, old_;
  bool had_ = false;
};

#define SKIP_WITHOUT_GNUPLOT() \
  if (!GnuplotAvailable()) GTEST_SKIP() << "gnuplot not installed (apt-get install gnuplot-nox)"

std::set<std::string> Matches(const std::string& text, const std::string& pattern) {
  std::set<std::string> found;
  const std::regex re(pattern);
  for (std::sregex_iterator it(text.begin(), text.end(), re), end; it != end; ++it) found.insert((*it)[1]);
  return found;
}

std::set<std::string> SvgIds(const std::string& svg) { return Matches(svg, R"(\sid=["']([^"']+)["'])"); }

// Ids that url(#X) and href="#X" point at.
std::set<std::string> SvgReferences(const std::string& svg) {
  std::set<std::string> refs = Matches(svg, R"(url\(#([^)]+)\))");
  for (const std::string& id : Matches(svg, R"(href=["']#([^"']+)["'])")) refs.insert(id);
  return refs;
}

// Runs `action`, which must throw GnuplotError, and returns its message.
std::string GnuplotErrorMessage(const std::function<void()>& action) {
  try {
    action();
  } catch (const GnuplotError& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected a GnuplotError";
  return "";
}

XyPlot SmallPlot() {
  XyPlot plot;
  plot.title = "distance error";
  plot.xlabel = "distance (in)";
  plot.ylabel = "error (in)";
  PlotSeries series;
  series.title = "flat_floor_down";
  series.x = {1, 2, 3, 4};
  series.y = {0.5, 1.5, 1.0, 2.0};
  series.style = "linespoints";
  plot.series.push_back(series);
  return plot;
}

ReportDocument SmallDocument() {
  ReportDocument doc;
  doc.title = "Report <1> & co";
  doc.facts = {"dataset: lab \"A\""};
  doc.summary = {{"ranging", ReportStatus::kPass, "error < 2 in"}, {"colors", ReportStatus::kNotMeasurable, "no frames"}};
  ReportSection ranging;
  ranging.id = "ranging";
  ranging.title = "Ranging";
  ranging.status = ReportStatus::kPass;
  ranging.paragraphs = {"Errors <small> & 'quoted'."};
  ReportTable table;
  table.id = "range-errors";
  table.caption = "Range errors";
  table.columns = {"band", "error (in)"};
  table.rows = {{"<2 ft", "0.35"}, {"a|b & \"c\"", "-1.5e-2"}};
  table.note = "n = 2";
  ranging.tables.push_back(table);
  ReportFigure png;
  png.id = "frame";
  png.caption = "A frame";
  png.good = "the floor is green";
  png.png = "Ma";  // not a real PNG: its base64 is worked out by hand below
  ranging.figures.push_back(png);
  ReportFigure svg;
  svg.id = "curve";
  svg.caption = "The curve";
  svg.svg = "<svg xmlns=\"http://www.w3.org/2000/svg\" xmlns:xlink=\"http://www.w3.org/1999/xlink\" viewBox=\"0 0 10 10\">"
            "<rect id=\"curve-r\" width=\"5\" height=\"5\"/></svg>";
  ranging.figures.push_back(svg);
  ReportSection colors;
  colors.id = "colors";
  colors.title = "Colours";
  colors.status = ReportStatus::kNotMeasurable;
  colors.not_measurable = "the dataset has no colors frames";
  doc.sections = {ranging, colors};
  return doc;
}

// ---------------------------------------------------------------- document

TEST(ReportDocument, StatusNames) {
  EXPECT_STREQ(ReportStatusName(ReportStatus::kPass), "pass");
  EXPECT_STREQ(ReportStatusName(ReportStatus::kWarn), "warn");
  EXPECT_STREQ(ReportStatusName(ReportStatus::kFail), "fail");
  EXPECT_STREQ(ReportStatusName(ReportStatus::kInfo), "info");
  EXPECT_STREQ(ReportStatusName(ReportStatus::kNotMeasurable), "not measurable");
}

TEST(ReportDocument, AllTablesInSectionOrder) {
  ReportDocument doc;
  doc.sections.resize(3);
  doc.sections[0].tables.resize(2);
  doc.sections[2].tables.resize(1);
  doc.sections[0].tables[0].id = "a";
  doc.sections[0].tables[1].id = "b";
  doc.sections[2].tables[0].id = "c";
  const std::vector<const ReportTable*> tables = AllTables(doc);
  ASSERT_EQ(tables.size(), 3u);
  EXPECT_EQ(tables[0]->id, "a");
  EXPECT_EQ(tables[1]->id, "b");
  EXPECT_EQ(tables[2]->id, "c");
}

// ---------------------------------------------------------------- CSV, HTML, Markdown

TEST(RenderCsv, QuotesCommaQuoteAndNewlineFields) {
  ReportTable table;
  table.id = "t";
  table.columns = {"name", "value, in"};
  table.rows = {{"a,b", "1"}, {"say \"hi\"", "2"}, {"two\nlines", "3"}, {"plain", ""}};
  EXPECT_EQ(RenderCsv(table),
            "name,\"value, in\"\n"
            "\"a,b\",1\n"
            "\"say \"\"hi\"\"\",2\n"
            "\"two\nlines\",3\n"
            "plain,\n");
}

TEST(RenderCsv, RowOfWrongWidthIsAProgrammingError) {
  ReportTable table;
  table.id = "t";
  table.columns = {"a", "b"};
  table.rows = {{"1"}};
  EXPECT_THROW(RenderCsv(table), std::invalid_argument);
}

TEST(EscapeHtml, EscapesTheFiveCharacters) {
  EXPECT_EQ(EscapeHtml("<a href=\"x\">Tom & 'Jerry'</a>"),
            "&lt;a href=&quot;x&quot;&gt;Tom &amp; &#39;Jerry&#39;&lt;/a&gt;");
  EXPECT_EQ(EscapeHtml("plain 1.5"), "plain 1.5");
}

TEST(RenderHtml, EscapesEveryCellAndReferencesNothingOutside) {
  const std::string html = RenderHtml(SmallDocument());
  EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);
  EXPECT_TRUE(Contains(html, "<meta charset=\"utf-8\">"));
  EXPECT_TRUE(Contains(html, "<meta name=\"viewport\""));
  EXPECT_TRUE(Contains(html, "<title>Report &lt;1&gt; &amp; co</title>"));
  // Every cell, escaped; numbers right-aligned.
  EXPECT_TRUE(Contains(html, "<td>&lt;2 ft</td>"));
  EXPECT_TRUE(Contains(html, "<td class=\"num\">0.35</td>"));
  EXPECT_TRUE(Contains(html, "<td>a|b &amp; &quot;c&quot;</td>"));
  EXPECT_TRUE(Contains(html, "<td class=\"num\">-1.5e-2</td>"));
  EXPECT_TRUE(Contains(html, "<p>Errors &lt;small&gt; &amp; &#39;quoted&#39;.</p>"));
  EXPECT_TRUE(Contains(html, "<li>dataset: lab &quot;A&quot;</li>"));
  EXPECT_FALSE(Contains(html, "<small>"));
  // The summary links to the sections; not measurable is said.
  EXPECT_TRUE(Contains(html, "<a href=\"#ranging\">Ranging</a>"));
  EXPECT_TRUE(Contains(html, "<section id=\"ranging\">"));
  EXPECT_TRUE(Contains(html, "not measurable: the dataset has no colors frames"));
  EXPECT_TRUE(Contains(html, "good: the floor is green"));
  // "Ma" is 0x4d 0x61: 010011 010110 0001(00) -> T W E =.
  EXPECT_TRUE(Contains(html, "src=\"data:image/png;base64,TWE=\""));
  EXPECT_TRUE(Contains(html, "<rect id=\"curve-r\" width=\"5\" height=\"5\"/>"));
  for (const char* external : {"http:", "https:", "src=\"//", "href=\"//", "file:", "<script"}) {
    EXPECT_FALSE(Contains(html, external)) << external;
  }
  for (const std::string& src : Matches(html, R"(src=\"([^"]*)\")")) EXPECT_EQ(src.rfind("data:", 0), 0u) << src;
  for (const std::string& href : Matches(html, R"(href=\"([^"]*)\")")) EXPECT_EQ(href.rfind("#", 0), 0u) << href;
}

TEST(RenderHtml, HasPrintRules) {
  const std::string html = RenderHtml(SmallDocument());
  EXPECT_TRUE(Contains(html, "@media print"));
  EXPECT_TRUE(Contains(html, "page-break-inside: avoid"));
}

TEST(RenderMarkdown, PipeTablesWithEscapedBars) {
  const std::string md = RenderMarkdown(SmallDocument());
  EXPECT_EQ(md.rfind("# Report <1> & co\n\n- dataset: lab \"A\"\n\n", 0), 0u) << md;
  EXPECT_TRUE(Contains(md, "| section | status | text |\n|---|---|---|\n| Ranging | pass | error < 2 in |\n"
                           "| Colours | not measurable | no frames |\n"))
      << md;
  EXPECT_TRUE(Contains(md, "| band | error (in) |\n|---|---:|\n| <2 ft | 0.35 |\n| a\\|b & \"c\" | -1.5e-2 |\n")) << md;
  EXPECT_TRUE(Contains(md, "## Colours\n\nstatus: **not measurable**\n\nnot measurable: the dataset has no colors frames\n"))
      << md;
  EXPECT_TRUE(Contains(md, "![A frame](figures/frame.png)\n\n*good: the floor is green*\n")) << md;
  EXPECT_TRUE(Contains(md, "![The curve](figures/curve.svg)\n")) << md;
}

TEST(ValidateReport, RejectsBadIdsDuplicatesAndRagged) {
  ReportDocument bad_id = SmallDocument();
  bad_id.sections[0].id = "Ranging";
  EXPECT_THROW(RenderHtml(bad_id), std::invalid_argument);
  ReportDocument duplicate = SmallDocument();
  duplicate.sections[0].figures[1].id = "frame";
  EXPECT_THROW(RenderMarkdown(duplicate), std::invalid_argument);
  ReportDocument ragged = SmallDocument();
  ragged.sections[0].tables[0].rows.push_back({"only one"});
  EXPECT_THROW(ValidateReport(ragged), std::invalid_argument);
  ReportDocument both = SmallDocument();
  both.sections[0].figures[0].svg = "<svg/>";
  EXPECT_THROW(ValidateReport(both), std::invalid_argument);
  ReportDocument dangling = SmallDocument();
  dangling.summary[0].section = "nowhere";
  EXPECT_THROW(ValidateReport(dangling), std::invalid_argument);
  EXPECT_NO_THROW(ValidateReport(SmallDocument()));
}

// ---------------------------------------------------------------- SVG text, datablocks

TEST(PrefixSvgIds, RenamesIdsAndReferencesOnly) {
  const std::string svg =
      "<svg viewBox=\"0 0 10 10\">\n"
      "<defs><path id='gpPt0' d='M0,0'/><clipPath id=\"clip1\"><rect width=\"1\"/></clipPath></defs>\n"
      "<g id=\"gnuplot_canvas\" clip-path=\"url(#clip1)\" filter='url(#textbox)'>\n"
      "<use xlink:href='#gpPt0'/><use href=\"#gpPt0\"/><image xlink:href='data:image/png;base64,AA'/>\n"
      "<text>id=\"literal\" url(#text) href=\"#x\"</text></g>\n"
      "</svg>\n";
  const std::string expected =
      "<svg viewBox=\"0 0 10 10\">\n"
      "<defs><path id='p1-gpPt0' d='M0,0'/><clipPath id=\"p1-clip1\"><rect width=\"1\"/></clipPath></defs>\n"
      "<g id=\"p1-gnuplot_canvas\" clip-path=\"url(#p1-clip1)\" filter='url(#p1-textbox)'>\n"
      "<use xlink:href='#p1-gpPt0'/><use href=\"#p1-gpPt0\"/><image xlink:href='data:image/png;base64,AA'/>\n"
      "<text>id=\"literal\" url(#text) href=\"#x\"</text></g>\n"
      "</svg>\n";
  EXPECT_EQ(PrefixSvgIds(svg, "p1"), expected);
}

TEST(StripSvgVolatile, DropsPrologTitleAndVersion) {
  const std::string svg =
      "<?xml version=\"1.0\" encoding=\"utf-8\"  standalone=\"no\"?>\n"
      "<svg \n viewBox=\"0 0 1 1\"\n>\n\n"
      "<title>Gnuplot</title>\n"
      "<desc>Produced by GNUPLOT 5.4 patchlevel 4 </desc>\n\n"
      "<g id=\"a\"><title>series</title></g>\n"
      "</svg>\n";
  EXPECT_EQ(StripSvgVolatile(svg),
            "<svg \n viewBox=\"0 0 1 1\"\n>\n\n\n"
            "<g id=\"a\"><title>series</title></g>\n"
            "</svg>\n");
}

TEST(Datablock, FormatsRowsNaNAndBreaks) {
  EXPECT_EQ(Datablock("d", {{1, 0.5}, {}, {kNaN, 1e-10}, {123456789012.0, -2.25}}),
            "$d << EOD\n1 0.5\n\nNaN 1e-10\n1.23456789e+11 -2.25\nEOD\n");
}

TEST(GnuplotQuote, SingleQuotesDoubled) {
  EXPECT_EQ(GnuplotQuote("it's `date` @x"), "'it''s `date` @x'");
  EXPECT_EQ(GnuplotQuote("two\nlines"), "'two lines'");
}

// ---------------------------------------------------------------- gnuplot

TEST(Gnuplot, TwoPrefixesGiveDisjointIdsThatResolve) {
  SKIP_WITHOUT_GNUPLOT();
  const std::string a = XyPlotSvg(SmallPlot(), "fig-a");
  const std::string b = XyPlotSvg(SmallPlot(), "fig-b");
  const std::set<std::string> ids_a = SvgIds(a), ids_b = SvgIds(b);
  ASSERT_FALSE(ids_a.empty());
  for (const std::string& id : ids_a) EXPECT_EQ(id.rfind("fig-a-", 0), 0u) << id;
  for (const std::string& id : ids_b) {
    EXPECT_EQ(id.rfind("fig-b-", 0), 0u) << id;
    EXPECT_EQ(ids_a.count(id), 0u) << id;
  }
  EXPECT_TRUE(ids_a.count("fig-a-gnuplot_canvas"));
  const std::set<std::string> refs = SvgReferences(a);
  EXPECT_FALSE(refs.empty());
  for (const std::string& ref : refs) EXPECT_TRUE(ids_a.count(ref)) << "dangling reference #" << ref;
}

TEST(Gnuplot, SamePlotGivesSameBytes) {
  SKIP_WITHOUT_GNUPLOT();
  const std::string first = XyPlotSvg(SmallPlot(), "p");
  const std::string second = XyPlotSvg(SmallPlot(), "p");
  EXPECT_EQ(first, second);
  EXPECT_EQ(first.rfind("<svg", 0), 0u);
  EXPECT_FALSE(Contains(first, "Produced by GNUPLOT"));
  EXPECT_FALSE(Contains(first, "<?xml"));
  EXPECT_FALSE(Contains(first, "<title>Gnuplot</title>"));
}

TEST(Gnuplot, TextFromDataIsLiteral) {
  SKIP_WITHOUT_GNUPLOT();
  XyPlot plot = SmallPlot();
  plot.title = "it's ^{up} @x & `date`";
  const std::string svg = XyPlotSvg(plot, "p");
  EXPECT_TRUE(Contains(svg, ">flat_floor_down<")) << "enhanced text ate the underscores";
  EXPECT_TRUE(Contains(svg, ">it's ^{up} @x &amp; `date`<"));
}

TEST(Gnuplot, LogScalePlotWithNaNAndReferencesRenders) {
  SKIP_WITHOUT_GNUPLOT();
  XyPlot plot;
  plot.title = "log";
  plot.log_x = plot.log_y = true;
  plot.diagonal = true;
  plot.x_marks = {3.0, 0.0};  // 0 cannot be shown on a log axis: left out
  PlotSeries series;
  series.title = "with gaps";
  series.x = {1, 2, kNaN, 4, 10, 20};
  series.y = {1, kNaN, 3, 5, 100, 0.0};
  series.style = "lines";
  plot.series.push_back(series);
  PlotSeries empty;
  empty.title = "no points";
  empty.x = {kNaN};
  empty.y = {1};
  plot.series.push_back(empty);
  plot.references.push_back({"paper: 1-2 in", 0.0, 24.0, 1.0, 2.0, "#999999"});
  plot.references.push_back({"limit", 1.0, 10.0, 50.0, 50.0, "#D55E00"});
  const std::string svg = XyPlotSvg(plot, "log");
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  EXPECT_TRUE(Contains(svg, ">with gaps<"));
  EXPECT_TRUE(Contains(svg, ">no points<"));
  EXPECT_TRUE(Contains(svg, ">paper: 1-2 in<"));
}

TEST(Gnuplot, PlotWithoutPointsRenders) {
  SKIP_WITHOUT_GNUPLOT();
  XyPlot plot;
  plot.title = "nothing yet";
  EXPECT_TRUE(Contains(XyPlotSvg(plot, "e"), ">nothing yet<"));
}

TEST(Gnuplot, BadStyleOrColourIsAProgrammingError) {
  XyPlot plot = SmallPlot();
  plot.series[0].style = "bars";
  EXPECT_THROW(XyPlotSvg(plot, "x"), std::invalid_argument);
  plot = SmallPlot();
  plot.series[0].color = "red'; system('x";
  EXPECT_THROW(XyPlotSvg(plot, "x"), std::invalid_argument);
}

TEST(Gnuplot, HeatMapWritesTheCellNumbers) {
  SKIP_WITHOUT_GNUPLOT();
  HeatMap map;
  map.title = "confusion (row %)";
  map.row_labels = {"floor_green", "target"};
  map.column_labels = {"floor_green", "target"};
  map.values = {{90.5, 9.5}, {30.0, kNaN}};
  const std::string svg = HeatMapSvg(map, "cm");
  EXPECT_TRUE(Contains(svg, ">90.5<"));
  EXPECT_TRUE(Contains(svg, ">9.5<"));
  EXPECT_TRUE(Contains(svg, ">30.0<"));
  EXPECT_FALSE(Contains(svg, ">NaN<")) << "an empty cell gets no number";
  EXPECT_TRUE(Contains(svg, ">floor_green<"));
}

TEST(Gnuplot, BarPlotRenders) {
  SKIP_WITHOUT_GNUPLOT();
  BarPlot plot;
  plot.title = "per band";
  plot.ylabel = "error (in)";
  plot.labels = {"<2 ft", "2-4 ft", "4-8 ft"};
  plot.series_titles = {"down", "up"};
  plot.values = {{0.5, 1.5, kNaN}, {0.7, 2.5, 4.0}};
  const std::string svg = BarPlotSvg(plot, "bars");
  EXPECT_TRUE(Contains(svg, ">2-4 ft<"));
  EXPECT_TRUE(Contains(svg, ">down<"));
  plot.values.pop_back();
  EXPECT_THROW(BarPlotSvg(plot, "bars"), std::invalid_argument);
}

TEST(Gnuplot, PngRenders) {
  SKIP_WITHOUT_GNUPLOT();
  const std::string png = RenderPng("plot x");
  EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
}

TEST(Gnuplot, MissingExecutableIsOneLineNotFound) {
  ScopedEnv env("ROVIO_GNUPLOT", "/nonexistent");
  EXPECT_FALSE(GnuplotAvailable());
  const std::string message = GnuplotErrorMessage([] { RenderSvg("plot x", "p"); });
  EXPECT_TRUE(Contains(message, "not found")) << message;
  EXPECT_FALSE(Contains(message, "\n")) << message;
}

// The pids of this process's children named `name`, zombies included.
std::vector<int> ChildrenNamed(const std::string& name) {
  std::vector<int> pids;
  for (const auto& entry : std::filesystem::directory_iterator("/proc")) {
    const std::string stat = ReadText(entry.path() / "stat");
    // "PID (COMM) STATE PPID ..."
    const size_t open = stat.find('('), close = stat.rfind(')');
    if (open == std::string::npos || close == std::string::npos) continue;
    int ppid = 0;
    char state = 0;
    if (std::sscanf(stat.c_str() + close + 1, " %c %d", &state, &ppid) != 2) continue;
    if (ppid == getpid() && stat.substr(open + 1, close - open - 1) == name) pids.push_back(std::stoi(stat));
  }
  return pids;
}

TEST(Gnuplot, EndlessScriptTimesOutAndLeavesNoProcess) {
  SKIP_WITHOUT_GNUPLOT();
  GnuplotOptions options;
  options.timeout_s = 1.0;
  EXPECT_EQ(GnuplotErrorMessage([&] { RenderSvg("while (1) { a = 1 }", "p", options); }),
            "gnuplot: timed out after 1 s");
  EXPECT_TRUE(ChildrenNamed("gnuplot").empty());
}

TEST(Gnuplot, ScriptErrorIsOneLine) {
  SKIP_WITHOUT_GNUPLOT();
  EXPECT_EQ(GnuplotErrorMessage([] { RenderSvg("plot sin(x) with foo", "p"); }),
            "gnuplot: unrecognized plot type (in: plot sin(x) with foo)");
}

TEST(Gnuplot, LargeScriptIsFedCompletely) {
  SKIP_WITHOUT_GNUPLOT();
  // Far more than a pipe buffer holds: stdin must be written while gnuplot reads.
  std::vector<std::vector<double>> rows;
  for (int i = 0; i < 40000; ++i) rows.push_back({i * 0.001, std::sin(i * 0.001)});
  const std::string svg = RenderSvg(Datablock("big", rows) + "plot $big with lines title 'sine'", "big");
  EXPECT_TRUE(Contains(svg, ">sine<"));
}

// ---------------------------------------------------------------- WriteReport

std::set<std::string> Entries(const std::filesystem::path& dir) {
  std::set<std::string> names;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) names.insert(entry.path().filename().string());
  return names;
}

TEST(WriteReport, WritesEveryFileAndNoTemporaries) {
  ScopedTestFolder folder("reports_test");
  const std::filesystem::path dir = folder.path() / "report";
  const ReportDocument doc = SmallDocument();
  WriteReport(doc, dir.string());
  EXPECT_EQ(Entries(dir), (std::set<std::string>{"figures", "report.html", "report.md", "tables"}));
  EXPECT_EQ(Entries(dir / "tables"), (std::set<std::string>{"range-errors.csv"}));
  EXPECT_EQ(Entries(dir / "figures"), (std::set<std::string>{"curve.svg", "frame.png"}));
  EXPECT_EQ(ReadText(dir / "tables" / "range-errors.csv"),
            "band,error (in)\n<2 ft,0.35\n\"a|b & \"\"c\"\"\",-1.5e-2\n");
  EXPECT_EQ(ReadText(dir / "figures" / "frame.png"), "Ma");
  EXPECT_EQ(ReadText(dir / "figures" / "curve.svg"), doc.sections[0].figures[1].svg);
  EXPECT_EQ(ReadText(dir / "report.html"), RenderHtml(doc));
  EXPECT_EQ(ReadText(dir / "report.md"), RenderMarkdown(doc));
}

TEST(WriteReport, InvalidDocumentWritesNothing) {
  ScopedTestFolder folder("reports_test");
  ReportDocument doc = SmallDocument();
  doc.sections[0].tables[0].id = "bad id";
  EXPECT_THROW(WriteReport(doc, (folder.path() / "report").string()), std::invalid_argument);
  EXPECT_FALSE(std::filesystem::exists(folder.path() / "report"));
}

}  // namespace
}  // namespace rovio
