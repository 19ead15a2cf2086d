#include "reports/report_document.h"

namespace rovio {

const char* ReportStatusName(ReportStatus status) {
  switch (status) {
    case ReportStatus::kPass:
      return "pass";
    case ReportStatus::kWarn:
      return "warn";
    case ReportStatus::kFail:
      return "fail";
    case ReportStatus::kInfo:
      return "info";
    case ReportStatus::kNotMeasurable:
      return "not measurable";
  }
  return "info";
}

std::vector<const ReportTable*> AllTables(const ReportDocument& document) {
  std::vector<const ReportTable*> tables;
  for (const ReportSection& section : document.sections) {
    for (const ReportTable& table : section.tables) tables.push_back(&table);
  }
  return tables;
}

}  // namespace rovio
