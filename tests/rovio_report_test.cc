// The Rovio's GetReport and navigation replies parsed by key (robot/rovio_report.h),
// on replies written by hand after the API document's captured one.

#include <gtest/gtest.h>

#include <string>

#include "robot/rovio_report.h"

namespace rovio {
namespace {

// A real robot's reply as ../shared/docs/rovio-http-api.md quotes it.
const std::string kCaptured =
    "Cmd = nav\n"
    "responses = 0|x=2940|y=1308|theta=2.995|room=0|ss=10444\n"
    "|beacon=0|beacon_x=0|next_room=2|next_room_ss=694\n"
    "|state=0|ui_status=0|resistance=0|sm=15|pp=0|flags=0005\n"
    "|brightness=6|resolution=3|video_compression=2|frame_rate=30\n"
    "|privilege=0|user_check=1|speaker_volume=31|mic_volume=16\n"
    "|wifi_ss=199|show_time=0|ddns_state=0|email_state=0\n"
    "|battery=120|charging=72|head_position=203|ac_freq=2\n";

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

std::string ErrorOf(const std::string& body) {
  try {
    ParseRovioReport(body);
  } catch (const ReplyFormatError& e) {
    return e.what();
  }
  return "(parsed)";
}

TEST(RovioReport, ParsesTheCapturedReply) {
  const RovioReport r = ParseRovioReport(kCaptured);
  EXPECT_EQ(r.response, 0);
  EXPECT_EQ(r.head_position, 203);
  EXPECT_EQ(r.battery, 120);
  EXPECT_EQ(r.charging, 72);
  EXPECT_EQ(r.flags, 5);  // home set (1) + IR on (4)
  EXPECT_EQ(r.state, 0);
  EXPECT_EQ(r.brightness, 6);
  EXPECT_EQ(r.resolution, 3);
  EXPECT_EQ(r.video_compression, 2);
  EXPECT_EQ(r.frame_rate, 30);
  EXPECT_DOUBLE_EQ(r.x, 2940);
  EXPECT_DOUBLE_EQ(r.y, 1308);
  EXPECT_DOUBLE_EQ(r.theta, 2.995);
  EXPECT_EQ(r.fields.at("wifi_ss"), "199");
  EXPECT_EQ(r.fields.at("ac_freq"), "2");
  EXPECT_EQ(r.fields.size(), 31u);  // every key of the reply, the response code aside
}

TEST(RovioReport, FlagsAreHexadecimal) {
  // Printed with 4 hex digits: 0x0006 = obstacle (2) + IR on (4); "000A" would be 10.
  EXPECT_EQ(ParseRovioReport(Replace(kCaptured, "flags=0005", "flags=0006")).flags, 6);
  EXPECT_EQ(ParseRovioReport(Replace(kCaptured, "flags=0005", "flags=000A")).flags, 10);
}

TEST(RovioReport, OlderFirmwareWithoutUiStatusAndFieldsInAnotherOrder) {
  std::string older = Replace(kCaptured, "|ui_status=0", "");
  // By key, never by position: move head_position to the front.
  older = Replace(older, "|head_position=203", "");
  older = Replace(older, "responses = 0|", "responses = 0|head_position=65|");
  const RovioReport r = ParseRovioReport(older);
  EXPECT_EQ(r.head_position, 65);
  EXPECT_EQ(r.fields.count("ui_status"), 0u);
  EXPECT_EQ(r.battery, 120);
}

TEST(RovioReport, ExtraFieldsAreKept) {
  const RovioReport r = ParseRovioReport(Replace(kCaptured, "|ac_freq=2", "|ac_freq=2|new_field=abc"));
  EXPECT_EQ(r.fields.at("new_field"), "abc");
  EXPECT_EQ(r.head_position, 203);
}

TEST(RovioReport, MissingFieldsAreNamed) {
  EXPECT_EQ(ErrorOf(Replace(kCaptured, "|head_position=203", "")), "head_position: missing");
  EXPECT_EQ(ErrorOf(Replace(kCaptured, "|battery=120", "")), "battery: missing");
  // A reply cut short in transfer loses its last line: battery, charging, head_position, ac_freq.
  EXPECT_EQ(ErrorOf(kCaptured.substr(0, kCaptured.find("|battery"))), "head_position: missing");
}

TEST(RovioReport, GarbledValuesAreNamed) {
  EXPECT_EQ(ErrorOf(Replace(kCaptured, "battery=120", "battery=12x")), "battery: not an integer: \"12x\"");
  EXPECT_EQ(ErrorOf(Replace(kCaptured, "head_position=203", "head_position=")), "head_position: not an integer: \"\"");
  EXPECT_EQ(ErrorOf(Replace(kCaptured, "theta=2.995", "theta=nan")), "theta: not a number: \"nan\"");
  EXPECT_EQ(ErrorOf(Replace(kCaptured, "resolution=3", "resolution=7")), "resolution: value 7 is outside [0, 3]");
  EXPECT_EQ(ErrorOf(Replace(kCaptured, "head_position=203", "head_position=999")),
            "head_position: value 999 is outside [0, 255]");
  EXPECT_EQ(ErrorOf(Replace(kCaptured, "|ac_freq=2", "|ac_freq=2|battery=99")), "battery: given twice");
  EXPECT_EQ(ErrorOf(Replace(kCaptured, "|ac_freq=2", "|ac_freq=2|garbage")),
            "field without a key=value form: \"garbage\"");
}

TEST(RovioReport, NotANavigationReply) {
  EXPECT_EQ(ErrorOf("<html><body>404 Not Found</body></html>"),
            "not a navigation reply (starts with \"<html><body>404 Not Found</body></html>\")");
  EXPECT_EQ(ErrorOf(""), "not a navigation reply (starts with \"\")");
  EXPECT_EQ(ErrorOf("Cmd = nav\n"), "responses: missing (empty reply)");
  EXPECT_EQ(ErrorOf("Cmd = nav\nresponses = x|head_position=1\n"), "responses: not a response code: \" x\"");
}

TEST(RovioReport, NavResponseCodes) {
  EXPECT_EQ(ParseNavResponse("Cmd = nav\nresponses = 0\n"), 0);
  EXPECT_EQ(ParseNavResponse("Cmd = nav\r\nresponses = 2\r\n"), 2);
  EXPECT_EQ(ParseNavResponse("Cmd = nav\nresponses = 0|state=0\n"), 0);
  EXPECT_THROW(ParseNavResponse("Cmd = nav\nstate=0\n"), ReplyFormatError);
  EXPECT_EQ(RovioResponseName(2), "ROBOT_BUSY");
  EXPECT_EQ(RovioResponseName(22), "PARAMETER_OUTOFRANGE");
  EXPECT_EQ(RovioResponseName(9), "code 9");
}

TEST(RovioReport, ResolutionsAreTheFirmwares) {
  // The firmware's table; the specification's page swaps 1 and 2.
  EXPECT_EQ(RovioResolutionSize(0).width, 176);
  EXPECT_EQ(RovioResolutionSize(0).height, 144);
  EXPECT_EQ(RovioResolutionSize(1).width, 320);
  EXPECT_EQ(RovioResolutionSize(1).height, 240);
  EXPECT_EQ(RovioResolutionSize(2).width, 352);
  EXPECT_EQ(RovioResolutionSize(2).height, 288);
  EXPECT_EQ(RovioResolutionSize(3).width, 640);
  EXPECT_EQ(RovioResolutionSize(3).height, 480);
  EXPECT_THROW(RovioResolutionSize(4), std::out_of_range);
}

}  // namespace
}  // namespace rovio
