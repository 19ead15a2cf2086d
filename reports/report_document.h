#pragma once

// A report for people, independent of how it is shown: a title, a summary of
// pass / warn / not-measurable lines (one per section, against the papers'
// figures), then sections of paragraphs, tables and figures. reports/
// renders it as one self-contained HTML page (html_report.h), Markdown
// (markdown_report.h) and CSV tables (csv_table.h). docs/metrics.md.

#include <string>
#include <utility>
#include <vector>

namespace rovio {

enum class ReportStatus { kPass, kWarn, kFail, kInfo, kNotMeasurable };
const char* ReportStatusName(ReportStatus status);  // "pass", "warn", "fail", "info", "not measurable"

struct ReportTable {
  std::string id;       // file name stem of tables/<id>.csv; [a-z0-9_-]+
  std::string caption;  // one line above the table
  std::vector<std::string> columns;
  std::vector<std::vector<std::string>> rows;  // each as long as `columns`
  std::string note;     // below the table; may be empty
};

struct ReportFigure {
  std::string id;       // unique in the document; [a-z0-9_-]+
  std::string caption;  // what it shows
  std::string good;     // what "good" looks like in it, one sentence
  std::string svg;      // an inline SVG document (gnuplot's, ids already unique) ...
  std::string png;      // ... or the bytes of a PNG (shown as a data URI); one of the two
};

struct ReportSection {
  std::string id;     // anchor; [a-z0-9_-]+
  std::string title;
  ReportStatus status = ReportStatus::kInfo;
  std::string not_measurable;  // set: the section is "not measurable: <this>" and has nothing else
  std::vector<std::string> paragraphs;
  std::vector<ReportTable> tables;
  std::vector<ReportFigure> figures;
};

struct SummaryLine {
  std::string section;  // section id it links to
  ReportStatus status = ReportStatus::kInfo;
  std::string text;     // "distance error 0.3 in under 2 ft (paper: 1-2 in)"
};

struct ReportDocument {
  std::string title;
  std::vector<std::string> facts;  // lines under the title: dataset, parameter file, tool version
  std::vector<SummaryLine> summary;
  std::vector<ReportSection> sections;
};

// A section or a table with only its name set, the rest to be filled in.
inline ReportSection MakeSection(std::string id, std::string title) {
  ReportSection s;
  s.id = std::move(id);
  s.title = std::move(title);
  return s;
}
inline ReportTable MakeTable(std::string id, std::string caption) {
  ReportTable t;
  t.id = std::move(id);
  t.caption = std::move(caption);
  return t;
}

// Every table of the document, sections in order.
std::vector<const ReportTable*> AllTables(const ReportDocument& document);

}  // namespace rovio
