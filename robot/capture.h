#pragma once

// Capturing a dataset (core/dataset.h, docs/dataset.md) from a Rovio through
// the client (robot/rovio_client.h): calibration placements, 360-degree scan
// stations, chessboard and colour frames. Every frame is written as it is
// taken, its image first and then the manifest, each atomically: a capture
// stopped at any point (the operator gone, the network lost, Ctrl-C) leaves a
// valid dataset of the frames already taken. Nothing about the connection but
// the robot's address is written (never a user or a password).

#include <opencv2/core.hpp>

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/dataset.h"
#include "core/lost_turn.h"
#include "robot/rovio_client.h"

namespace rovio {

using CaptureProgress = std::function<void(const std::string&)>;                // may be empty
void ReportProgress(const CaptureProgress& progress, const std::string& line);  // nothing when empty

// The dataset folder being captured into.
class CaptureDataset {
 public:
  // A new dataset in `dir` (which must not exist or be empty), or with `append`
  // the one there (its manifest must load). Throws InputError naming `dir`.
  CaptureDataset(const std::string& dir, bool append, const std::string& robot_address);

  const Dataset& dataset() const { return dataset_; }
  // Writes images/<id>.png, then adds the frame (its image set here) and saves the manifest.
  void AddFrame(Frame frame, const cv::Mat& image);
  void SetBoard(const Board& board);
  // One more than the largest `step` of the set's frames (0 when none): calibration placements.
  int NextStep(const std::string& set) const;
  int NextStation() const;  // one more than the largest scan station (0 when none)
  int FrameCount(const std::string& set) const;

 private:
  Dataset dataset_;
};

// MoveHead, tried again (up to 3 times) while the head does not get there:
// with lost commands, two in a row are lost now and then.
void MoveHeadSurely(RovioClient& client, HeadPosition head);
// Moves the head to `head` unless GetReport says it is there already.
void EnsureHead(RovioClient& client, HeadPosition head);

// ---------------------------------------------------------------------------
// Calibration placements.

struct CalibrationCaptureOptions {
  std::vector<double> distances_m;  // horizontal, the down camera to the obstacle face
  // The up camera's offset ahead of the down one: the up frames' distance_m is
  // the placement's distance less this.
  double up_ahead_m = 0.015;
  // Nearer than this (down camera to face) the up head does not see the base:
  // only the down head's image is taken (a baseboard's top or a box's edge would
  // pass for a base the fit cannot use).
  double up_from_m = 0.35;
  std::string obstacle = "box";  // label of the obstacle when the placer names none
};

// Puts the robot (or has it put) `distance_m` from the face for placement
// `index`, its head at `head`. Returns the obstacle's label ("" for the
// options' label), or nullopt to stop the capture (the frames taken are kept);
// throws to fail it.
using PlaceRobot = std::function<std::optional<std::string>(double distance_m, int index, HeadPosition head)>;

struct CaptureSummary {
  int frames = 0;
  int placements = 0;    // calibration distances, scan steps or views taken
  bool stopped = false;  // the placer or the operator stopped it before the end
};

// Per distance: placed, then an image with each head (the one already in place
// first, to spare a head move; only the down head nearer than up_from_m); both frames share the placement's `step`,
// every third placement is in the test split (as `rovio synth`'s).
CaptureSummary CaptureCalibration(RovioClient& client, CaptureDataset& out, const CalibrationCaptureOptions& options,
                                  const PlaceRobot& place, const CaptureProgress& progress);

// ---------------------------------------------------------------------------
// One 360-degree scan station: the papers' control sequence.

struct ScanCaptureOptions {
  int steps = 18;
  double step_deg = 20.0;             // one Turn20 per step, counter-clockwise
  std::optional<CommandedMove> move;  // how the robot got to this station (stations after 0)
  // Explore's live check: the view after a turn compared with the one before
  // (core/lost_turn.h); an unchanged view is a lost turn, made up with another
  // command before the step's image is kept. Off: the images are kept as taken
  // (the mapper finds lost turns itself).
  bool make_up_lost_turns = false;
  int max_turn_commands = 4;  // per step, with make_up_lost_turns
  LostTurnOptions lost_turn;
};

struct ScanStationLog {
  int station = 0;
  int steps = 0;
  int turn_commands = 0;              // Turn20 commands sent, the closing turn's included
  int lost_turns = 0;                 // detected and made up (make_up_lost_turns)
  std::vector<int> lost_before_step;  // the step whose image each lost turn preceded (steps: the closing turn)
  // Each frame written, with the client's snapshot ordinal that took it (RovioClient::snapshots_taken - 1).
  std::vector<std::pair<std::string, int>> frames;
  cv::Mat last_view;  // the image after the closing turn (with make_up_lost_turns), or the last one kept
};

// Per step the images of both heads (alternating which goes first, so one head
// move per step), then a 20-degree turn; the last turn closes the circle and is
// followed by no image. Frames `scan`, station `station`, steps 0..N-1,
// commanded_yaw_deg 0 then step_deg, the move on step 0.
ScanStationLog CaptureScanStation(RovioClient& client, CaptureDataset& out, int station,
                                  const ScanCaptureOptions& options, const CaptureProgress& progress);

// Turns `turns` x 20 degrees (left: counter-clockwise), each confirmed by the
// view of the head now up changing (made up while it does not, up to
// `max_commands` per turn). `view` is that head's image before; it becomes the
// image after the last turn. Returns the lost turns detected.
int TurnConfirmed(RovioClient& client, int turns, bool left, cv::Mat& view, int max_commands,
                  const LostTurnOptions& lost_turn, int* commands_sent = nullptr);

// ---------------------------------------------------------------------------
// Chessboard and colour frames.

// Before view `index`: arranges it (asks the operator to move the board, or
// holds the simulator's panel); false stops the capture.
using ArrangeView = std::function<bool(int index)>;

struct ChessboardView {
  bool found = false;
  int views_found = 0;    // so far, this one included
  double coverage = 0.0;  // fraction of the image's 8 x 6 cells that a found board's corners fell in
};

// `count` chessboard frames (head `head`); per frame findChessboardCorners on
// it and a progress line: found or not, views found so far, coverage.
CaptureSummary CaptureChessboard(RovioClient& client, CaptureDataset& out, int count, const Board& board,
                                 HeadPosition head, const ArrangeView& arrange, const CaptureProgress& progress);

// `count` colour frames to label later (no masks), each after `arrange`.
CaptureSummary CaptureColors(RovioClient& client, CaptureDataset& out, int count, HeadPosition head,
                             const ArrangeView& arrange, const CaptureProgress& progress);

}  // namespace rovio
