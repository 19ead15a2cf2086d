#include "robot/capture.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <sstream>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/text_format.h"

namespace rovio {
namespace {

namespace fs = std::filesystem;

std::string Padded(int value, int width) {
  std::ostringstream out;
  out << std::setw(width) << std::setfill('0') << value;
  return out.str();
}

Head DatasetHead(HeadPosition head) { return head == HeadPosition::kUp ? Head::kUp : Head::kDown; }
HeadPosition Other(HeadPosition head) { return head == HeadPosition::kUp ? HeadPosition::kDown : HeadPosition::kUp; }

// The stop the head is at or nearest to (the middle counts as down).
HeadPosition CurrentHead(RovioClient& client) {
  const int position = client.GetReport().head_position;
  return HeadPositionReached(HeadPosition::kUp, position) ? HeadPosition::kUp : HeadPosition::kDown;
}

}  // namespace

void ReportProgress(const CaptureProgress& progress, const std::string& line) {
  if (progress) progress(line);
}

CaptureDataset::CaptureDataset(const std::string& dir, bool append, const std::string& robot_address) {
  std::error_code error;
  if (append) {
    if (!fs::exists(fs::path(dir) / "manifest.json", error)) {
      throw InputError(dir, "--append", "no manifest.json to append to");
    }
    dataset_ = LoadDataset(dir);
    return;
  }
  if (fs::exists(dir, error) && (!fs::is_directory(dir, error) || !fs::is_empty(dir, error))) {
    throw InputError(dir, "--out", "exists and is not an empty folder (use --append to add to a dataset)");
  }
  fs::create_directories(fs::path(dir) / "images", error);
  if (error) throw InputError(dir, "--out", "cannot create the folder: " + error.message());
  dataset_.dir = dir;
  dataset_.name = fs::path(dir).filename().string();
  if (dataset_.name.empty()) dataset_.name = "capture";
  // The robot's address only: never a user or a password.
  dataset_.generator = {{"tool", "rovio capture"}, {"rovio", robot_address}};
  SaveManifest(dataset_);
}

void CaptureDataset::AddFrame(Frame frame, const cv::Mat& image) {
  frame.image = "images/" + frame.id + ".png";
  std::vector<uchar> png;
  if (!cv::imencode(".png", image, png)) throw InputError(dataset_.PathOf(frame.image), "", "cannot encode the image");
  fs::create_directories(fs::path(dataset_.dir) / "images");
  WriteFileAtomic(dataset_.PathOf(frame.image), std::string(png.begin(), png.end()));
  dataset_.frames.push_back(std::move(frame));
  SaveManifest(dataset_);
}

void CaptureDataset::SetBoard(const Board& board) {
  dataset_.board = board;
  SaveManifest(dataset_);
}

int CaptureDataset::NextStep(const std::string& set) const {
  int next = 0;
  for (const Frame* frame : dataset_.FramesOfSet(set)) {
    if (frame->step) next = std::max(next, *frame->step + 1);
  }
  return next;
}

int CaptureDataset::NextStation() const {
  int next = 0;
  for (const Frame* frame : dataset_.FramesOfSet("scan")) {
    if (frame->station) next = std::max(next, *frame->station + 1);
  }
  return next;
}

int CaptureDataset::FrameCount(const std::string& set) const {
  return static_cast<int>(dataset_.FramesOfSet(set).size());
}

void MoveHeadSurely(RovioClient& client, HeadPosition head) {
  constexpr int kTries = 3;  // each MoveHead sends up to 2 commands: 6 lost in a row is rare
  for (int attempt = 1;; ++attempt) {
    try {
      client.MoveHead(head);
      return;
    } catch (const RovioError& e) {
      if (e.kind() != RovioError::Kind::kHeadNotMoved || attempt == kTries) throw;
    }
  }
}

void EnsureHead(RovioClient& client, HeadPosition head) {
  if (!HeadPositionReached(head, client.GetReport().head_position)) MoveHeadSurely(client, head);
}

CaptureSummary CaptureCalibration(RovioClient& client, CaptureDataset& out, const CalibrationCaptureOptions& options,
                                  const PlaceRobot& place, const CaptureProgress& progress) {
  CaptureSummary summary;
  const int first_step = out.NextStep("calibration");
  HeadPosition head = CurrentHead(client);
  for (size_t i = 0; i < options.distances_m.size(); ++i) {
    const double distance = options.distances_m[i];
    const int step = first_step + static_cast<int>(i);
    const std::optional<std::string> obstacle = place(distance, static_cast<int>(i), head);
    if (!obstacle) {
      summary.stopped = true;
      break;
    }
    const bool both = distance >= options.up_from_m;
    if (!both) head = HeadPosition::kDown;
    for (int taken = 0; taken < (both ? 2 : 1); ++taken) {
      if (taken == 1) head = Other(head);
      EnsureHead(client, head);
      const cv::Mat image = client.Snapshot();
      Frame frame;
      frame.id = "calib_" + Padded(step, 3) + "_" + HeadPositionName(head);
      frame.set = "calibration";
      frame.head = DatasetHead(head);
      frame.distance_m = head == HeadPosition::kUp ? distance - options.up_ahead_m : distance;
      frame.obstacle = obstacle->empty() ? options.obstacle : *obstacle;
      frame.step = step;
      frame.split = i % 3 == 2 ? "test" : "train";
      out.AddFrame(frame, image);
      ++summary.frames;
    }
    ++summary.placements;
    ReportProgress(progress, "capture calibration: " + std::to_string(i + 1) + "/" +
                                 std::to_string(options.distances_m.size()) + ": " + FixedDigits(distance, 3) + " m, " +
                                 (both ? "both heads" : "down head"));
  }
  return summary;
}

int TurnConfirmed(RovioClient& client, int turns, bool left, cv::Mat& view, int max_commands,
                  const LostTurnOptions& lost_turn, int* commands_sent) {
  int lost = 0;
  for (int turn = 0; turn < turns; ++turn) {
    for (int command = 1;; ++command) {
      client.Turn20(left);
      if (commands_sent) ++*commands_sent;
      cv::Mat after = client.Snapshot();
      const bool unchanged = ViewUnchanged(view, after, lost_turn);
      view = after;
      if (!unchanged) break;
      ++lost;
      if (command == max_commands) {
        throw RovioError(RovioError::Kind::kBadReply, client.address(), "/rev.cgi action 18",
                         "the view did not change after " + std::to_string(max_commands) + " turn commands");
      }
    }
  }
  return lost;
}

ScanStationLog CaptureScanStation(RovioClient& client, CaptureDataset& out, int station,
                                  const ScanCaptureOptions& options, const CaptureProgress& progress) {
  ScanStationLog log;
  log.station = station;
  HeadPosition head = CurrentHead(client);
  EnsureHead(client, head);
  cv::Mat view = client.Snapshot();  // the first image of the step, with the head now up
  for (int step = 0; step < options.steps; ++step) {
    for (int taken = 0; taken < 2; ++taken) {
      if (taken == 1) {
        head = Other(head);
        MoveHeadSurely(client, head);
        view = client.Snapshot();
      }
      Frame frame;
      frame.id = "scan_s" + std::to_string(station) + "_k" + Padded(step, 2) + "_" + HeadPositionName(head);
      frame.set = "scan";
      frame.head = DatasetHead(head);
      frame.station = station;
      frame.step = step;
      frame.commanded_yaw_deg = step == 0 ? 0.0 : options.step_deg;
      if (step == 0) frame.commanded_move = options.move;
      out.AddFrame(frame, view);
      log.frames.emplace_back(frame.id, client.snapshots_taken() - 1);
    }
    ++log.steps;
    // The turn to the next step (after the last: the closing turn).
    int lost = 0;
    if (options.make_up_lost_turns) {
      lost = TurnConfirmed(client, 1, true, view, options.max_turn_commands, options.lost_turn, &log.turn_commands);
    } else {
      client.Turn20(true);
      ++log.turn_commands;
      if (step + 1 < options.steps) view = client.Snapshot();
    }
    for (int i = 0; i < lost; ++i) log.lost_before_step.push_back(step + 1);
    log.lost_turns += lost;
    ReportProgress(
        progress,
        "capture scan: station " + std::to_string(station) + " step " + std::to_string(step + 1) + "/" +
            std::to_string(options.steps) + ": both heads, turn " + FixedDigits(options.step_deg, 0) + " deg" +
            (lost > 0 ? " (" + std::to_string(lost) + " lost turn" + (lost > 1 ? "s" : "") + " made up)" : ""));
  }
  log.last_view = view;
  return log;
}

namespace {

// The fraction of an 8 x 6 grid over the image that `corners` reach, marked into `cells`.
double MarkCoverage(cv::Mat& cells, const std::vector<cv::Point2f>& corners, cv::Size image) {
  for (const cv::Point2f& p : corners) {
    const int cx = std::clamp(static_cast<int>(p.x * cells.cols / image.width), 0, cells.cols - 1);
    const int cy = std::clamp(static_cast<int>(p.y * cells.rows / image.height), 0, cells.rows - 1);
    cells.at<uchar>(cy, cx) = 1;
  }
  return static_cast<double>(cv::countNonZero(cells)) / cells.total();
}

}  // namespace

CaptureSummary CaptureChessboard(RovioClient& client, CaptureDataset& out, int count, const Board& board,
                                 HeadPosition head, const ArrangeView& arrange, const CaptureProgress& progress) {
  CaptureSummary summary;
  out.SetBoard(board);
  EnsureHead(client, head);
  const int first = out.FrameCount("chessboard");
  cv::Mat cells = cv::Mat::zeros(6, 8, CV_8U);
  int found_views = 0;
  double coverage = 0.0;
  for (int i = 0; i < count; ++i) {
    if (!arrange(i)) {
      summary.stopped = true;
      break;
    }
    const cv::Mat image = client.Snapshot();
    cv::Mat grey;
    cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
    std::vector<cv::Point2f> corners;
    const bool found = cv::findChessboardCorners(grey, cv::Size(board.cols, board.rows), corners,
                                                 cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE);
    if (found) {
      ++found_views;
      coverage = MarkCoverage(cells, corners, image.size());
    }
    Frame frame;
    frame.id = "board_" + Padded(first + i, 3);
    frame.set = "chessboard";
    frame.head = DatasetHead(head);
    out.AddFrame(frame, image);
    ++summary.frames;
    ++summary.placements;
    ReportProgress(progress, "capture chessboard: " + std::to_string(i + 1) + "/" + std::to_string(count) + ": board " +
                                 (found ? "found" : "NOT found") + ", " + std::to_string(found_views) +
                                 " views with the board, " + FixedDigits(100.0 * coverage, 0) +
                                 " % of the image covered");
  }
  return summary;
}

CaptureSummary CaptureColors(RovioClient& client, CaptureDataset& out, int count, HeadPosition head,
                             const ArrangeView& arrange, const CaptureProgress& progress) {
  CaptureSummary summary;
  EnsureHead(client, head);
  const int first = out.FrameCount("colors");
  for (int i = 0; i < count; ++i) {
    if (!arrange(i)) {
      summary.stopped = true;
      break;
    }
    Frame frame;
    frame.id = "colors_" + Padded(first + i, 3);
    frame.set = "colors";
    frame.head = DatasetHead(head);
    out.AddFrame(frame, client.Snapshot());
    ++summary.frames;
    ++summary.placements;
    ReportProgress(progress,
                   "capture colors: " + std::to_string(i + 1) + "/" + std::to_string(count) + ": " + frame.id);
  }
  return summary;
}

}  // namespace rovio
