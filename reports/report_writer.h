#pragma once

// Renderers of a ReportDocument and the files they go to.
//   RenderHtml: one self-contained page: styles inline, SVG figures inline,
//     PNG figures as data URIs, no script and no external reference, so it
//     opens offline and no request leaves it; readable on a laptop, printable
//     (print styles: no page break inside a figure or table).
//   RenderMarkdown: the same summary and tables in GitHub-flavoured Markdown;
//     figures as links to figures/<id>.svg|png beside the file.
//   RenderCsv: one table, RFC 4180 (fields with , " or newline quoted, "
//     doubled), header row first, "\n" line ends.
// WriteReport writes DIR/report.html, DIR/report.md, DIR/tables/<id>.csv and
// DIR/figures/<id>.svg|png, each atomically (core/atomic_file.h).

#include <string>

#include "reports/report_document.h"

namespace rovio {

std::string RenderHtml(const ReportDocument& document);
std::string RenderMarkdown(const ReportDocument& document);
std::string RenderCsv(const ReportTable& table);

// HTML-escapes & < > " '.
std::string EscapeHtml(const std::string& text);

// Throws std::invalid_argument (a programming error) unless every section,
// table and figure id is [a-z0-9_-]+ and unique among its kind, every table
// row is as long as its columns, every figure has exactly one of svg and png
// and every summary line names a section. The renderers and WriteReport call it.
void ValidateReport(const ReportDocument& document);

// Also throws InputError when a folder or file cannot be written.
void WriteReport(const ReportDocument& document, const std::string& dir);

}  // namespace rovio
