#include "robot/rovio_report.h"

#include <charconv>
#include <cmath>
#include <optional>
#include <vector>

#include "core/text_format.h"

namespace rovio {
namespace {

// A short printable excerpt of untrusted text, for messages.
std::string Excerpt(const std::string& text) {
  std::string out;
  for (char c : text.substr(0, 40)) out += (c >= 32 && c < 127) ? c : ' ';
  if (text.size() > 40) out += "...";
  return "\"" + out + "\"";
}

std::optional<long> ParseInteger(const std::string& text, int base = 10) {
  long value = 0;
  const char* end = text.data() + text.size();
  const auto [ptr, error] = std::from_chars(text.data(), end, value, base);
  if (text.empty() || error != std::errc() || ptr != end) return std::nullopt;
  return value;
}

std::optional<double> ParseReal(const std::string& text) {
  double value = 0.0;
  const char* end = text.data() + text.size();
  const auto [ptr, error] = std::from_chars(text.data(), end, value);
  if (text.empty() || error != std::errc() || ptr != end || !std::isfinite(value)) return std::nullopt;
  return value;
}

// The text after the "Cmd = nav" line, which every navigation reply starts with.
std::string NavPayload(const std::string& body) {
  const size_t newline = body.find('\n');
  const std::string first = TrimSpace(body.substr(0, newline));
  if (first != "Cmd = nav") {
    throw ReplyFormatError("not a navigation reply (starts with " + Excerpt(body) + ")");
  }
  return newline == std::string::npos ? "" : body.substr(newline + 1);
}

// "responses = N" (spaces optional) -> N.
int ResponseCode(const std::string& item) {
  const size_t eq = item.find('=');
  if (eq == std::string::npos || TrimSpace(item.substr(0, eq)) != "responses") {
    throw ReplyFormatError("responses: missing (reply has " + Excerpt(item) + ")");
  }
  const std::optional<long> code = ParseInteger(TrimSpace(item.substr(eq + 1)));
  if (!code || *code < 0 || *code > 255) {
    throw ReplyFormatError("responses: not a response code: " + Excerpt(item.substr(eq + 1)));
  }
  return static_cast<int>(*code);
}

std::vector<std::string> SplitFields(const std::string& payload) {
  std::string joined;
  for (char c : payload) {
    if (c != '\n' && c != '\r') joined += c;
  }
  std::vector<std::string> items;
  size_t start = 0;
  while (start <= joined.size()) {
    const size_t bar = joined.find('|', start);
    const std::string item = TrimSpace(joined.substr(start, bar == std::string::npos ? std::string::npos : bar - start));
    if (!item.empty()) items.push_back(item);
    if (bar == std::string::npos) break;
    start = bar + 1;
  }
  return items;
}

int IntegerField(const std::map<std::string, std::string>& fields, const std::string& key, long min, long max,
                 int base = 10) {
  const auto it = fields.find(key);
  if (it == fields.end()) throw ReplyFormatError(key + ": missing");
  const std::optional<long> value = ParseInteger(it->second, base);
  if (!value) throw ReplyFormatError(key + ": not an integer: " + Excerpt(it->second));
  if (*value < min || *value > max) {
    throw ReplyFormatError(key + ": value " + it->second + " is outside [" + std::to_string(min) + ", " +
                           std::to_string(max) + "]");
  }
  return static_cast<int>(*value);
}

double RealField(const std::map<std::string, std::string>& fields, const std::string& key) {
  const auto it = fields.find(key);
  if (it == fields.end()) throw ReplyFormatError(key + ": missing");
  const std::optional<double> value = ParseReal(it->second);
  if (!value) throw ReplyFormatError(key + ": not a number: " + Excerpt(it->second));
  return *value;
}

}  // namespace

std::string RovioResponseName(int code) {
  switch (code) {
    case kRovioSuccess: return "SUCCESS";
    case kRovioFailure: return "FAILURE";
    case kRovioBusy: return "ROBOT_BUSY";
    case kRovioNotImplemented: return "FEATURE_NOT_IMPLEMENTED";
    case kRovioUnknownAction: return "UNKNOWN_CGI_ACTION";
    case kRovioParameterOutOfRange: return "PARAMETER_OUTOFRANGE";
    case kRovioNoParameter: return "NO_PARAMETER";
    default: return "code " + std::to_string(code);
  }
}

int ParseNavResponse(const std::string& body) {
  const std::vector<std::string> items = SplitFields(NavPayload(body));
  if (items.empty()) throw ReplyFormatError("responses: missing (empty reply)");
  return ResponseCode(items.front());
}

RovioReport ParseRovioReport(const std::string& body) {
  const std::vector<std::string> items = SplitFields(NavPayload(body));
  if (items.empty()) throw ReplyFormatError("responses: missing (empty reply)");
  RovioReport report;
  report.response = ResponseCode(items.front());
  for (size_t i = 1; i < items.size(); ++i) {
    const size_t eq = items[i].find('=');
    if (eq == std::string::npos || eq == 0) throw ReplyFormatError("field without a key=value form: " + Excerpt(items[i]));
    const std::string key = TrimSpace(items[i].substr(0, eq));
    if (!report.fields.emplace(key, TrimSpace(items[i].substr(eq + 1))).second) {
      throw ReplyFormatError(key + ": given twice");
    }
  }
  const auto& f = report.fields;
  report.head_position = IntegerField(f, "head_position", 0, 255);
  report.battery = IntegerField(f, "battery", 0, 255);
  report.charging = IntegerField(f, "charging", 0, 255);
  report.flags = IntegerField(f, "flags", 0, 0xFFFF, 16);  // printed as 4 hex digits
  report.state = IntegerField(f, "state", 0, 255);
  report.brightness = IntegerField(f, "brightness", 0, 6);
  report.resolution = IntegerField(f, "resolution", 0, 3);
  report.video_compression = IntegerField(f, "video_compression", 0, 2);
  report.frame_rate = IntegerField(f, "frame_rate", 0, 32);
  report.x = RealField(f, "x");
  report.y = RealField(f, "y");
  report.theta = RealField(f, "theta");
  return report;
}

ImageSize RovioResolutionSize(int res_type) {
  // The firmware's table (the specification's page swaps 1 and 2).
  switch (res_type) {
    case 0: return {176, 144};
    case 1: return {320, 240};
    case 2: return {352, 288};
    case 3: return {640, 480};
    default: throw std::out_of_range("resolution " + std::to_string(res_type) + " is outside [0, 3]");
  }
}

}  // namespace rovio
