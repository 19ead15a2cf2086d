#include "reports/report_writer.h"

#include <filesystem>
#include <regex>
#include <set>
#include <stdexcept>

#include "core/atomic_file.h"
#include "core/error.h"
#include "reports/gnuplot.h"

namespace rovio {
namespace {

// ---------------------------------------------------------------- checks

void CheckId(const std::string& id, const std::string& what, std::set<std::string>& seen) {
  static const std::regex kId("[a-z0-9_-]+");
  if (!std::regex_match(id, kId)) throw std::invalid_argument(what + " id \"" + id + "\" is not [a-z0-9_-]+");
  if (!seen.insert(id).second) throw std::invalid_argument(what + " id \"" + id + "\" is used twice");
}

void CheckTableShape(const ReportTable& table) {
  for (size_t r = 0; r < table.rows.size(); ++r) {
    if (table.rows[r].size() != table.columns.size()) {
      throw std::invalid_argument("table \"" + table.id + "\": row " + std::to_string(r) + " has " +
                                  std::to_string(table.rows[r].size()) + " cells for " +
                                  std::to_string(table.columns.size()) + " columns");
    }
  }
}

void CheckFigure(const ReportFigure& figure) {
  if (figure.svg.empty() == figure.png.empty()) {
    throw std::invalid_argument("figure \"" + figure.id + "\": needs exactly one of svg and png");
  }
}

const ReportSection* FindSection(const ReportDocument& document, const std::string& id) {
  for (const ReportSection& section : document.sections) {
    if (section.id == id) return &section;
  }
  return nullptr;
}

// ---------------------------------------------------------------- text helpers

bool LooksNumeric(const std::string& cell) {
  // "12", "-0.35", "1.2e-3", "87.5 %", "+4": right-aligned in tables.
  static const std::regex kNumber(R"(\s*[-+]?(\d+(\.\d*)?|\.\d+)([eE][-+]?\d+)?\s*%?\s*)");
  return !cell.empty() && std::regex_match(cell, kNumber);
}

// A column is numeric when every non-empty cell of it is (and one at least).
std::vector<bool> NumericColumns(const ReportTable& table) {
  std::vector<bool> numeric(table.columns.size(), !table.rows.empty());
  std::vector<bool> any(table.columns.size(), false);
  for (const std::vector<std::string>& row : table.rows) {
    for (size_t c = 0; c < row.size() && c < numeric.size(); ++c) {
      if (row[c].empty()) continue;
      any[c] = true;
      if (!LooksNumeric(row[c])) numeric[c] = false;
    }
  }
  for (size_t c = 0; c < numeric.size(); ++c) numeric[c] = numeric[c] && any[c];
  return numeric;
}

std::string Base64(const std::string& bytes) {
  static const char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (size_t i = 0; i < bytes.size(); i += 3) {
    const size_t n = std::min<size_t>(3, bytes.size() - i);
    unsigned value = 0;
    for (size_t k = 0; k < 3; ++k) {
      value = (value << 8) | (k < n ? static_cast<unsigned char>(bytes[i + k]) : 0u);
    }
    for (size_t k = 0; k < 4; ++k) {
      out += k <= n ? kAlphabet[(value >> (18 - 6 * k)) & 63] : '=';
    }
  }
  return out;
}

std::string StatusClass(ReportStatus status) {
  return status == ReportStatus::kNotMeasurable ? "nm" : ReportStatusName(status);
}

std::string FigureFileName(const ReportFigure& figure) {
  return figure.id + (figure.svg.empty() ? ".png" : ".svg");
}

// ---------------------------------------------------------------- HTML

const char kStyle[] = R"(
:root { color-scheme: light; }
body { font-family: system-ui, -apple-system, "Segoe UI", Roboto, "Helvetica Neue", Arial, "Noto Sans",
       "Liberation Sans", sans-serif; font-size: 16px; line-height: 1.5; color: #1f2328; background: #ffffff;
       margin: 0; }
main { max-width: 1100px; margin: 0 auto; padding: 24px 28px 48px; }
h1 { font-size: 1.9em; margin: 0.2em 0 0.3em; }
h2 { font-size: 1.4em; margin: 1.8em 0 0.4em; padding-bottom: 0.2em; border-bottom: 1px solid #d0d7de; }
ul.facts { color: #57606a; padding-left: 1.2em; margin: 0 0 1.2em; }
a { color: #0550ae; }
table { border-collapse: collapse; margin: 0.4em 0; font-size: 0.85em; }
th, td { border: 1px solid #d0d7de; padding: 3px 7px; text-align: left; vertical-align: top; }
td { white-space: nowrap; }
td:last-child, th:last-child { white-space: normal; }
th { background: #f0f3f6; font-weight: 600; }
tbody tr:nth-child(even) { background: #f6f8fa; }
td.num, th.num { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
.scroll { overflow-x: auto; }
figure { margin: 1.2em 0; }
figcaption { color: #1f2328; margin: 0.3em 0; }
figcaption .good { display: block; font-style: italic; color: #57606a; }
figure svg, figure img { display: block; width: 100%; max-width: 100%; height: auto; }
p.note { color: #57606a; font-size: 0.9em; margin: 0.2em 0 0; }
p.not-measurable { font-style: italic; color: #57606a; }
.badge { display: inline-block; min-width: 4.5em; padding: 1px 8px; border-radius: 10px; font-size: 0.8em;
         font-weight: 600; text-align: center; color: #ffffff; white-space: nowrap; vertical-align: middle; }
.badge.pass { background: #1a7f37; }
.badge.warn { background: #bf8700; }
.badge.fail { background: #cf222e; }
.badge.info { background: #6e7781; }
.badge.nm { color: #1f2328; background: repeating-linear-gradient(45deg, #d0d7de 0 6px, #eaeef2 6px 12px); }
h2 .badge { margin-left: 0.6em; }
@media print {
  body { font-size: 11pt; }
  main { max-width: none; padding: 0; }
  a { color: inherit; text-decoration: none; }
  .scroll { overflow: visible; }
  figure, table, tr, .badge { break-inside: avoid; page-break-inside: avoid; }
  h2 { break-after: avoid; page-break-after: avoid; }
  .badge, th, tbody tr:nth-child(even) { -webkit-print-color-adjust: exact; print-color-adjust: exact; }
}
)";

std::string Badge(ReportStatus status) {
  return "<span class=\"badge " + StatusClass(status) + "\">" + EscapeHtml(ReportStatusName(status)) + "</span>";
}

// The SVG without what HTML does not want: an XML prolog or DOCTYPE, and the
// namespace declarations (the HTML parser puts <svg> and xlink:href in their
// namespaces by itself), so that no "http:" stands in the page at all.
std::string InlineSvg(const std::string& svg) {
  std::string out = StripSvgVolatile(svg);
  for (const std::string declaration :
       {" xmlns=\"http://www.w3.org/2000/svg\"", " xmlns:xlink=\"http://www.w3.org/1999/xlink\""}) {
    const size_t at = out.find(declaration);
    if (at != std::string::npos) out.erase(at, declaration.size());
  }
  return out;
}

std::string HtmlTable(const ReportTable& table) {
  const std::vector<bool> numeric = NumericColumns(table);
  std::string s = "<figure class=\"table\" id=\"table-" + table.id + "\">\n";
  if (!table.caption.empty()) s += "<figcaption>" + EscapeHtml(table.caption) + "</figcaption>\n";
  s += "<div class=\"scroll\"><table>\n<thead><tr>";
  for (size_t c = 0; c < table.columns.size(); ++c) {
    s += std::string(numeric[c] ? "<th class=\"num\">" : "<th>") + EscapeHtml(table.columns[c]) + "</th>";
  }
  s += "</tr></thead>\n<tbody>\n";
  for (const std::vector<std::string>& row : table.rows) {
    s += "<tr>";
    for (const std::string& cell : row) {
      s += std::string(LooksNumeric(cell) ? "<td class=\"num\">" : "<td>") + EscapeHtml(cell) + "</td>";
    }
    s += "</tr>\n";
  }
  s += "</tbody>\n</table></div>\n";
  if (!table.note.empty()) s += "<p class=\"note\">" + EscapeHtml(table.note) + "</p>\n";
  return s + "</figure>\n";
}

std::string HtmlFigure(const ReportFigure& figure) {
  std::string s = "<figure id=\"figure-" + figure.id + "\">\n";
  if (figure.svg.empty()) {
    s += "<img src=\"data:image/png;base64," + Base64(figure.png) + "\" alt=\"" + EscapeHtml(figure.caption) + "\">\n";
  } else {
    s += InlineSvg(figure.svg) + "\n";
  }
  s += "<figcaption>" + EscapeHtml(figure.caption);
  if (!figure.good.empty()) s += "<span class=\"good\">good: " + EscapeHtml(figure.good) + "</span>";
  return s + "</figcaption>\n</figure>\n";
}

std::string HtmlSection(const ReportSection& section) {
  std::string s = "<section id=\"" + section.id + "\">\n";
  s += "<h2>" + EscapeHtml(section.title) + Badge(section.status) + "</h2>\n";
  if (!section.not_measurable.empty()) {
    return s + "<p class=\"not-measurable\">not measurable: " + EscapeHtml(section.not_measurable) +
           "</p>\n</section>\n";
  }
  for (const std::string& paragraph : section.paragraphs) s += "<p>" + EscapeHtml(paragraph) + "</p>\n";
  for (const ReportTable& table : section.tables) s += HtmlTable(table);
  for (const ReportFigure& figure : section.figures) s += HtmlFigure(figure);
  return s + "</section>\n";
}

std::string HtmlSummary(const ReportDocument& document) {
  if (document.summary.empty()) return "";
  std::string s = "<table class=\"summary\">\n<thead><tr><th>section</th><th>status</th><th>result</th></tr></thead>\n<tbody>\n";
  for (const SummaryLine& line : document.summary) {
    const ReportSection* section = FindSection(document, line.section);
    s += "<tr><td><a href=\"#" + line.section + "\">" + EscapeHtml(section->title) + "</a></td><td>" +
         Badge(line.status) + "</td><td>" + EscapeHtml(line.text) + "</td></tr>\n";
  }
  return s + "</tbody>\n</table>\n";
}

// ---------------------------------------------------------------- Markdown

std::string MarkdownCell(const std::string& text) {
  std::string out;
  for (const char c : text) {
    if (c == '|') {
      out += "\\|";
    } else if (c == '\n' || c == '\r') {
      out += ' ';
    } else {
      out += c;
    }
  }
  return out;
}

std::string MarkdownRow(const std::vector<std::string>& cells) {
  std::string s = "|";
  for (const std::string& cell : cells) {
    s += ' ';
    s += MarkdownCell(cell);
    s += " |";
  }
  return s + "\n";
}

std::string MarkdownTable(const std::vector<std::string>& columns, const std::vector<std::vector<std::string>>& rows,
                          const std::vector<bool>& numeric) {
  std::string s = MarkdownRow(columns) + "|";
  for (size_t c = 0; c < columns.size(); ++c) s += numeric[c] ? "---:|" : "---|";
  s += "\n";
  for (const std::vector<std::string>& row : rows) s += MarkdownRow(row);
  return s;
}

// Brackets would end the image's alt text early.
std::string MarkdownAlt(const std::string& text) {
  std::string out;
  for (const char c : MarkdownCell(text)) {
    if (c == '[' || c == ']') out += '\\';
    out += c;
  }
  return out;
}

std::string MarkdownSection(const ReportSection& section) {
  std::string s = "## " + MarkdownCell(section.title) + "\n\nstatus: **" + ReportStatusName(section.status) + "**\n\n";
  if (!section.not_measurable.empty()) return s + "not measurable: " + section.not_measurable + "\n\n";
  for (const std::string& paragraph : section.paragraphs) s += paragraph + "\n\n";
  for (const ReportTable& table : section.tables) {
    if (!table.caption.empty()) s += "**" + MarkdownCell(table.caption) + "**\n\n";
    s += MarkdownTable(table.columns, table.rows, NumericColumns(table)) + "\n";
    if (!table.note.empty()) s += table.note + "\n\n";
  }
  for (const ReportFigure& figure : section.figures) {
    s += "![" + MarkdownAlt(figure.caption) + "](figures/" + FigureFileName(figure) + ")\n\n";
    if (!figure.good.empty()) s += "*good: " + MarkdownCell(figure.good) + "*\n\n";
  }
  return s;
}

// ---------------------------------------------------------------- CSV

std::string CsvField(const std::string& field) {
  if (field.find_first_of(",\"\n\r") == std::string::npos) return field;
  std::string out = "\"";
  for (const char c : field) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

std::string CsvRow(const std::vector<std::string>& fields) {
  std::string s;
  for (size_t i = 0; i < fields.size(); ++i) {
    if (i > 0) s += ',';
    s += CsvField(fields[i]);
  }
  return s + "\n";
}

}  // namespace

void ValidateReport(const ReportDocument& document) {
  std::set<std::string> sections, tables, figures;
  for (const ReportSection& section : document.sections) {
    CheckId(section.id, "section", sections);
    for (const ReportTable& table : section.tables) {
      CheckId(table.id, "table", tables);
      CheckTableShape(table);
    }
    for (const ReportFigure& figure : section.figures) {
      CheckId(figure.id, "figure", figures);
      CheckFigure(figure);
    }
  }
  for (const SummaryLine& line : document.summary) {
    if (FindSection(document, line.section) == nullptr) {
      throw std::invalid_argument("summary line \"" + line.text + "\": no section \"" + line.section + "\"");
    }
  }
}

std::string EscapeHtml(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string RenderHtml(const ReportDocument& document) {
  ValidateReport(document);
  std::string s = "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n";
  s += "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n";
  s += "<title>" + EscapeHtml(document.title) + "</title>\n<style>" + kStyle + "</style>\n</head>\n<body>\n<main>\n";
  s += "<h1>" + EscapeHtml(document.title) + "</h1>\n";
  if (!document.facts.empty()) {
    s += "<ul class=\"facts\">\n";
    for (const std::string& fact : document.facts) s += "<li>" + EscapeHtml(fact) + "</li>\n";
    s += "</ul>\n";
  }
  s += HtmlSummary(document);
  for (const ReportSection& section : document.sections) s += HtmlSection(section);
  return s + "</main>\n</body>\n</html>\n";
}

std::string RenderMarkdown(const ReportDocument& document) {
  ValidateReport(document);
  std::string s = "# " + MarkdownCell(document.title) + "\n\n";
  for (const std::string& fact : document.facts) s += "- " + MarkdownCell(fact) + "\n";
  if (!document.facts.empty()) s += "\n";
  if (!document.summary.empty()) {
    std::vector<std::vector<std::string>> rows;
    for (const SummaryLine& line : document.summary) {
      rows.push_back({FindSection(document, line.section)->title, ReportStatusName(line.status), line.text});
    }
    s += MarkdownTable({"section", "status", "text"}, rows, {false, false, false}) + "\n";
  }
  for (const ReportSection& section : document.sections) s += MarkdownSection(section);
  return s;
}

std::string RenderCsv(const ReportTable& table) {
  CheckTableShape(table);
  std::string s = CsvRow(table.columns);
  for (const std::vector<std::string>& row : table.rows) s += CsvRow(row);
  return s;
}

void WriteReport(const ReportDocument& document, const std::string& dir) {
  ValidateReport(document);
  const std::filesystem::path root(dir);
  for (const char* folder : {"tables", "figures"}) {
    std::error_code error;
    std::filesystem::create_directories(root / folder, error);
    if (error) throw InputError((root / folder).string(), "", "cannot create the folder: " + error.message());
  }
  for (const ReportTable* table : AllTables(document)) {
    WriteFileAtomic((root / "tables" / (table->id + ".csv")).string(), RenderCsv(*table));
  }
  for (const ReportSection& section : document.sections) {
    for (const ReportFigure& figure : section.figures) {
      WriteFileAtomic((root / "figures" / FigureFileName(figure)).string(),
                      figure.svg.empty() ? figure.png : figure.svg);
    }
  }
  WriteFileAtomic((root / "report.md").string(), RenderMarkdown(document));
  WriteFileAtomic((root / "report.html").string(), RenderHtml(document));
}

}  // namespace rovio
