// `rovio calibrate` run as a real process: every kind of bad input is exit 2,
// exactly one line on stderr naming the file and the reason, and no parameter
// file or report left behind; hand-recorded points of a known robot give a
// parameter file the runtime reads, with the robot's geometry.

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <cstdio>
#include <filesystem>
#include <string>

#include "core/camera_model.h"
#include "core/json_fields.h"
#include "core/ranging.h"
#include "core/robot_params.h"
#include "tests/command_line_util.h"
#include "tests/floor_rows_util.h"

namespace rovio {
namespace {

namespace fs = std::filesystem;

class CalibrateCli : public CommandLineTest {
 protected:
  CalibrateCli() : CommandLineTest("rovio_calibrate_cli") {}

  void SetUp() override {
    CommandLineTest::SetUp();
    if (HasFatalFailure()) return;
    source_ = SourceDir();
    ASSERT_FALSE(source_.empty());
    fs::create_directories(dir_ / "hand");
    // A dataset of hand-recorded points only: no frames.
    WriteText(dir_ / "hand" / "manifest.json",
              R"({"format": "rovio-dataset", "version": 1, "name": "hand", "frames": []})");
  }

  // Exit 2, one line naming `file` and containing `reason`, no output.
  void ExpectBadInput(const std::string& args, const std::string& file, const std::string& reason) {
    const CommandResult r = RunBadInput("calibrate " + args + " --quiet --out " + ShellQuote(Params()) + " --report " +
                                        ShellQuote(Report()));
    EXPECT_TRUE(Contains(r.err, "rovio: " + file + ": ")) << "expected the file " << file << ":\n" << r.err;
    EXPECT_TRUE(Contains(r.err, reason)) << "expected \"" << reason << "\":\n" << r.err;
    EXPECT_FALSE(fs::exists(Params())) << "a parameter file was written";
    EXPECT_FALSE(fs::exists(Report())) << "a report was written";
    for (const fs::directory_entry& e : fs::directory_iterator(dir_)) {
      EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << "left behind: " << e.path();
    }
  }

  std::string Params() const { return (dir_ / "out.params.json").string(); }
  std::string Report() const { return (dir_ / "report").string(); }
  std::string Hand() const { return ShellQuote((dir_ / "hand").string()); }

  // Points of rovio-a as a person would record them: each head at its own
  // distances, the stereo pairs on the down lines.
  std::string GoodPoints() const {
    const RobotParams robot = RovioA();
    return HandPointsCsv(robot);
  }
  RobotParams RovioA() const {
    RobotParams robot = LoadRobotParams((source_ / "datasets/robots/rovio-a.params.json").string());
    robot.camera.distortion = {0, 0, 0, 0, 0};  // --no-chessboard's camera: no lens distortion,
    robot.camera.cx = 319.5;                     // principal point at the image centre, fx = fy
    robot.camera.cy = 239.5;
    robot.camera.fx = robot.camera.fy;
    return robot;
  }
  std::string WritePoints(const std::string& name, const std::string& text) {
    WriteText(dir_ / name, text);
    return (dir_ / name).string();
  }

  fs::path source_;
};

TEST_F(CalibrateCli, HelpListsTheOptions) {
  const CommandResult r = Run("calibrate --help");
  EXPECT_EQ(r.code, 0) << r.err;
  for (const char* option : {"DATASET_DIR", "--out", "--report", "--fix-heights", "--no-chessboard", "--points",
                             "--hfov-deg", "--quiet"}) {
    EXPECT_TRUE(Contains(r.out, option)) << option;
  }
}

TEST_F(CalibrateCli, FewerPointsThanParametersPlusOne) {
  const std::string csv = WritePoints("few.csv", "distance_m,head,row\n0.5,down,300\n1.0,down,200\n0.5,up,380\n1,up,290\n");
  ExpectBadInput(Hand() + " --points " + ShellQuote(csv), csv,
                 "4 points, fewer than the flat-floor fit's 5 parameters + 1");
}

TEST_F(CalibrateCli, AllPointsAtOneDistance) {
  std::string text = "distance_m,head,row\n";
  for (int i = 0; i < 4; ++i) text += "1.0,down," + std::to_string(200 + i) + "\n1.0,up," + std::to_string(280 + i) + "\n";
  const std::string csv = WritePoints("one.csv", text);
  ExpectBadInput(Hand() + " --points " + ShellQuote(csv), csv, "are at one distance");
}

TEST_F(CalibrateCli, NanOrInfiniteValues) {
  const std::string csv = WritePoints("nan.csv", "distance_m,head,row\n0.5,down,300\n1.0,down,NaN\n");
  ExpectBadInput(Hand() + " --points " + ShellQuote(csv), csv, "line 3: row: NaN or infinite value");
  const std::string inf = WritePoints("inf.csv", "distance_m,head,row\ninf,down,300\n");
  ExpectBadInput(Hand() + " --points " + ShellQuote(inf), inf, "line 2: distance_m: NaN or infinite value");
}

TEST_F(CalibrateCli, RowsThatDecreaseWhereTheyMustIncrease) {
  std::string text = GoodPoints();
  // The 0.3 m down line gets a row above the 0.4 m one's.
  const size_t at = text.find("0.300000,down,");
  ASSERT_NE(at, std::string::npos);
  const size_t row = at + std::string("0.300000,down,").size();
  text.replace(row, text.find(',', row) - row, "250.0");
  const std::string csv = WritePoints("order.csv", text);
  ExpectBadInput(Hand() + " --points " + ShellQuote(csv) + " --no-chessboard", csv,
                 "rows must grow as the distance shrinks");
}

TEST_F(CalibrateCli, CsvWithAnUnknownHeader) {
  // The header is optional, but one naming other columns is refused rather than misread.
  std::string text = GoodPoints();
  text = "distance,head,row" + text.substr(text.find('\n'));
  const std::string csv = WritePoints("misnamed.csv", text);
  ExpectBadInput(Hand() + " --points " + ShellQuote(csv), csv, "unknown header");
}

TEST_F(CalibrateCli, ChessboardThatIsNeverFound) {
  // Three grey images where a 9x6 board should be.
  const fs::path data = dir_ / "boardless";
  fs::create_directories(data / "images");
  Json frames = Json::array();
  for (int i = 0; i < 3; ++i) {
    const std::string name = "images/board_" + std::to_string(i) + ".png";
    cv::imwrite((data / name).string(), cv::Mat(480, 640, CV_8UC3, cv::Scalar(128, 128, 128)));
    frames.push_back({{"id", "board_" + std::to_string(i)}, {"image", name}, {"set", "chessboard"}});
  }
  const Json manifest = {{"format", "rovio-dataset"}, {"version", 1}, {"name", "boardless"},
                         {"board", {{"cols", 9}, {"rows", 6}, {"square_m", 0.025}}}, {"frames", frames}};
  WriteText(data / "manifest.json", manifest.dump(1));
  const std::string csv = WritePoints("good.csv", GoodPoints());
  ExpectBadInput(ShellQuote(data.string()) + " --points " + ShellQuote(csv), (data / "manifest.json").string(),
                 "was found in 0 of 3 images");
}

TEST_F(CalibrateCli, OtherBadInput) {
  ExpectBadInput(ShellQuote((dir_ / "nowhere").string()), (dir_ / "nowhere" / "manifest.json").string(), "");
  ExpectBadInput(Hand(), (dir_ / "hand" / "manifest.json").string(), "no calibration frames");
  const std::string csv = WritePoints("good.csv", GoodPoints());
  ExpectBadInput(Hand() + " --points " + ShellQuote(csv) + " --hfov-deg 200", "--hfov-deg", "outside [1, 179]");
}

// --report draws its figures with gnuplot: without it the command stops at
// once (one line, exit 2, nothing written); without --report it is not needed.
TEST_F(CalibrateCli, ReportWithoutGnuplotIsOneLineAndNothingWritten) {
  const std::string csv = WritePoints("good.csv", GoodPoints());
  const ScopedEnvironment no_gnuplot("ROVIO_GNUPLOT", (dir_ / "no-such-gnuplot").string());
  ExpectBadInput(Hand() + " --points " + ShellQuote(csv) + " --no-chessboard", "gnuplot", "not found");
  const CommandResult r =
      Run("calibrate " + Hand() + " --points " + ShellQuote(csv) + " --no-chessboard --quiet --out " + ShellQuote(Params()));
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::exists(Params()));
}

TEST_F(CalibrateCli, HandRecordedPointsGiveTheRobotsParameterFile) {
  const std::string csv = WritePoints("good.csv", GoodPoints());
  const CommandResult r = Run("calibrate " + Hand() + " --points " + ShellQuote(csv) +
                              " --no-chessboard --quiet --out " + ShellQuote(Params()) + " --report " +
                              ShellQuote(Report()));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err, "") << "--quiet must silence stderr";
  EXPECT_TRUE(Contains(r.out, "calibrated hand")) << r.out;
  const RobotParams truth = RovioA();
  const RobotParams fitted = LoadRobotParams(Params());
  // Exact points: the geometry comes back (to the 6 decimals of the file).
  EXPECT_NEAR(fitted.camera.fy, truth.camera.fy, 0.01);
  for (Head head : {Head::kDown, Head::kUp}) {
    EXPECT_NEAR(fitted.head(head).height_m, truth.head(head).height_m, 1e-5) << HeadName(head);
    EXPECT_NEAR(fitted.head(head).pitch_deg, truth.head(head).pitch_deg, 1e-4) << HeadName(head);
  }
  // A points file does not pair the heads' distances: the nominal head offsets.
  EXPECT_NEAR(fitted.up.forward_m - fitted.down.forward_m, 0.015, 1e-12);
  const RangingSection section = LoadRangingSection(fitted, Params());
  EXPECT_FALSE(section.bands.empty());
  EXPECT_TRUE(fs::exists(fs::path(Report()) / "calibration.json"));
  EXPECT_FALSE(fs::exists(fs::path(Report()) / "calibration.png")) << "the OpenCV picture is gone";
  const Json report = ReadJsonFile((fs::path(Report()) / "calibration.json").string());
  EXPECT_EQ(report["hfov"]["source"], "focal_length");
  // The report for people: the fitted focal length and the papers' figures.
  const std::string markdown = ReadText(fs::path(Report()) / "report.md");
  char fy[32];
  std::snprintf(fy, sizeof fy, "| fy | %.2f |", fitted.camera.fy);
  EXPECT_TRUE(Contains(markdown, fy)) << fy << "\n" << markdown;

  const std::string html = ReadText(fs::path(Report()) / "report.html");
  EXPECT_TRUE(Contains(html, "<svg")) << "figures are inline";
  EXPECT_FALSE(Contains(html, "src=\"http")) << "self-contained";
  for (const char* table : {"parameters", "heads", "curves", "rejected_frames", "cross_validation", "test_split"}) {
    EXPECT_TRUE(fs::exists(fs::path(Report()) / "tables" / (std::string(table) + ".csv"))) << table;
  }
  const std::string parameters = ReadText(fs::path(Report()) / "tables" / "parameters.csv");
  EXPECT_EQ(parameters.rfind("parameter,value,standard error,unit,from\n", 0), 0u) << parameters;
  // Exact points: every rejected-frames row would be a mistake; the CSV has its header only.
  EXPECT_EQ(ReadText(fs::path(Report()) / "tables" / "rejected_frames.csv"), "frame,stage,reason\n");
  // Hand points have no test split: each paper band's summary line is "not
  // measurable", with the first paper's figure and the target beside it.
  EXPECT_TRUE(Contains(markdown, "| not measurable | test split under 2 ft: no test placement (paper 1-2 in, target < 1 in) |"))
      << markdown;
  EXPECT_TRUE(Contains(markdown, "test split 3-4 ft: no test placement (paper 3-4 in, target < 2 in)")) << markdown;
  for (const char* figure : {"base_rows", "cv_range_error", "predicted_error", "test_range_error"}) {
    const std::string svg = ReadText(fs::path(Report()) / "figures" / (std::string(figure) + ".svg"));
    EXPECT_NE(svg.find("<svg"), std::string::npos) << figure;
  }
  // Without --quiet there is progress on stderr.
  fs::remove(Params());
  const CommandResult loud =
      Run("calibrate " + Hand() + " --points " + ShellQuote(csv) + " --no-chessboard --out " + ShellQuote(Params()));
  EXPECT_EQ(loud.code, 0);
  EXPECT_TRUE(Contains(loud.err, "calibrate: ")) << loud.err;
}

}  // namespace
}  // namespace rovio
