#pragma once

// The Rovio's plain-text replies to `/rev.cgi?Cmd=nav`: the response code of any
// navigation command and GetReport's fields (docs/robot.md,
// ../shared/docs/rovio-http-api.md). Pure parsing, no network: what arrives is
// untrusted, so every problem is a ReplyFormatError naming the field.

#include <map>
#include <stdexcept>
#include <string>

namespace rovio {

// A reply that does not have the robot's format. The message names the field.
class ReplyFormatError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Rovio navigation response codes (the firmware's numbering).
enum RovioResponse : int {
  kRovioSuccess = 0,
  kRovioFailure = 1,
  kRovioBusy = 2,
  kRovioNotImplemented = 3,
  kRovioUnknownAction = 4,
  kRovioParameterOutOfRange = 22,
  kRovioNoParameter = 23,
};

// "SUCCESS", "ROBOT_BUSY", ... or "code N" for the codes without a name here.
std::string RovioResponseName(int code);

// GetReport (action 1). Fields this project reads are members; every field of
// the reply, these included, is in `fields` as text.
struct RovioReport {
  int response = 0;
  int head_position = 0;  // ~204 low, 135-140 middle, ~65 high
  int battery = 0;        // < 100 off, 100-106 going home, 106-127 normal
  int charging = 0;
  int flags = 0;          // bit 1 home set, 2 obstacle (IR on only), 4 IR on
  int state = 0;          // 0 idle, 1 going home, 2 docking, 3 path, 4 recording
  int brightness = 0;     // 0-6
  int resolution = 0;     // 0 176x144, 1 320x240, 2 352x288, 3 640x480
  int video_compression = 0;
  int frame_rate = 0;
  // Beacon estimates: meaningless without a NorthStar projector; never relied on.
  double x = 0.0;
  double y = 0.0;
  double theta = 0.0;
  std::map<std::string, std::string> fields;
};

// The `responses = N` code of a navigation reply ("Cmd = nav\nresponses = 0\n").
int ParseNavResponse(const std::string& body);

// A full GetReport reply. Keys are matched by name, never by position; unknown
// keys are kept in `fields`; a missing or non-numeric field that the struct
// holds, a duplicate key or a value out of its range is a ReplyFormatError.
RovioReport ParseRovioReport(const std::string& body);

// The image size of a ChangeResolution.cgi ResType (0..3); throws
// std::out_of_range otherwise.
struct ImageSize {
  int width = 0;
  int height = 0;
};
ImageSize RovioResolutionSize(int res_type);

}  // namespace rovio
