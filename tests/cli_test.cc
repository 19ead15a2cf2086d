// The `rovio` command line, run as a real process: help, usage errors, bad input
// to `rovio synth` (exit 2, exactly one line on stderr naming the file and the
// field or problem, nothing left behind) and one short successful render.

#include <gtest/gtest.h>

#include <filesystem>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "core/json_fields.h"
#include "tests/command_line_util.h"

namespace rovio {
namespace {

namespace fs = std::filesystem;

class Cli : public CommandLineTest {
 protected:
  Cli() : CommandLineTest("rovio_cli_test") {}

  void SetUp() override {
    CommandLineTest::SetUp();
    if (HasFatalFailure()) return;
    source_ = SourceDir();
    ASSERT_FALSE(source_.empty());
  }

  // The one-line stderr of a bad-input run, checked: exit 2, one line, no output folder.
  std::string ExpectBadInput(const std::string& args) {
    const CommandResult r = RunBadInput(args);
    EXPECT_TRUE(!r.err.empty() && r.err.back() == '\n') << r.err;
    EXPECT_TRUE(Contains(r.err, "rovio: ")) << r.err;
    ExpectNoOutput();
    return r.err;
  }

  // Nothing named out* (the dataset, out.partial-PID, out.old-PID) in the test folder.
  void ExpectNoOutput() const { ExpectNothingNamed("out"); }

  std::string Out() const { return ShellQuote((dir_ / "out").string()); }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }

  Json RobotA() const { return ReadJsonFile((source_ / "datasets/robots/rovio-a.params.json").string()); }

  std::string WriteJson(const std::string& name, const Json& json) {
    WriteText(dir_ / name, json.dump(2));
    return Path(name);
  }

  fs::path source_;
};

const char* kSceneHead = R"({"format": "rovio-scene", "version": 1, "name": "t", "floor": {"material": "carpet"},)";

// --- Help and usage ----------------------------------------------------------------------------

TEST_F(Cli, Help) {
  CommandResult r = Run("--help");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(Contains(r.out, "synth")) << r.out;
  r = Run("synth --help");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(Contains(r.out, "OUT_DIR")) << r.out;
  for (const char* option : {"--robot", "--world", "--sets", "--seed", "--clean", "--force", "--quiet"}) {
    EXPECT_TRUE(Contains(r.out, option)) << option;
  }
  ExpectNoOutput();
}

// One built-in world a line: the world files shipped in datasets/worlds/
// (materials.json is not a world), nothing on stderr, nothing written.
TEST_F(Cli, ListWorlds) {
  const CommandResult r = Run("synth --list-worlds");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;
  std::set<std::string> listed;
  std::stringstream lines(r.out);
  for (std::string line; std::getline(lines, line);) {
    EXPECT_FALSE(line.empty());
    EXPECT_TRUE(listed.insert(line).second) << "listed twice: " << line;
  }
  std::set<std::string> shipped;
  for (const fs::directory_entry& e : fs::directory_iterator(source_ / "datasets/worlds")) {
    if (e.path().extension() == ".json" && e.path().stem() != "materials") shipped.insert(e.path().stem().string());
  }
  EXPECT_EQ(listed, shipped);
  for (const char* world : {"lab", "arena", "range"}) EXPECT_TRUE(listed.count(world)) << world;
  ExpectNoOutput();
}

TEST_F(Cli, NoSubcommand) {
  const std::string err = ExpectBadInput("");
  EXPECT_TRUE(Contains(err, "subcommand")) << err;
}

TEST_F(Cli, UnknownOption) {
  ExpectBadInput("--bogus");
  const std::string err = ExpectBadInput("synth " + Out() + " --bogus");
  EXPECT_TRUE(Contains(err, "--bogus")) << err;
}

TEST_F(Cli, MissingOutDir) {
  const std::string err = ExpectBadInput("synth --sets scan");
  EXPECT_TRUE(Contains(err, "OUT_DIR")) << err;
}

// --- Bad input to rovio synth --------------------------------------------------------------------

TEST_F(Cli, MalformedSceneJson) {
  const std::string scene = Path("broken.scene.json");
  WriteText(scene, std::string(kSceneHead) + "\n  \"objects\": [\n");
  const std::string err = ExpectBadInput("synth " + Out() + " --world " + ShellQuote(scene) + " --sets scan --quiet");
  EXPECT_TRUE(Contains(err, scene + ": invalid JSON: ")) << err;
}

TEST_F(Cli, SceneWithUnknownObjectType) {
  const std::string scene = Path("pyramid.scene.json");
  WriteText(scene, std::string(kSceneHead) +
                       R"( "objects": [{"type": "room", "x_m": [0, 4], "y_m": [-1, 1]},
                                       {"type": "pyramid", "center": [1, 0]}]})");
  const std::string err = ExpectBadInput("synth " + Out() + " --world " + ShellQuote(scene) + " --sets scan --quiet");
  EXPECT_TRUE(Contains(err, scene + ": objects[1].type: unknown value \"pyramid\"")) << err;
}

TEST_F(Cli, UnknownSet) {
  std::string err = ExpectBadInput("synth " + Out() + " --sets scan,pictures --quiet");
  EXPECT_TRUE(Contains(err, "--sets: unknown set \"pictures\"")) << err;
  err = ExpectBadInput("synth " + Out() + " --sets , --quiet");
  EXPECT_TRUE(Contains(err, "--sets: no set to render")) << err;
}

TEST_F(Cli, UnknownWorld) {
  const std::string world = Path("atlantis");  // neither a built-in name nor a file
  const std::string err = ExpectBadInput("synth " + Out() + " --world " + ShellQuote(world) + " --sets scan --quiet");
  EXPECT_TRUE(Contains(err, world + ": cannot open file")) << err;
}

TEST_F(Cli, NonEmptyOutputFolderWithoutForce) {
  const fs::path out = dir_ / "out";
  fs::create_directories(out / "images");
  WriteText(out / "notes.txt", "precious\n");
  WriteText(out / "images" / "a.png", "not really a png");
  const CommandResult r = RunBadInput("synth " + Out() + " --sets calibration --quiet");
  EXPECT_TRUE(Contains(r.err, out.string() + ": output folder is not empty (use --force to replace it)")) << r.err;
  // Untouched: the same two files with the same bytes, and no sibling folders.
  size_t entries = 0;
  for (const fs::directory_entry& e : fs::recursive_directory_iterator(out)) entries += e.is_regular_file();
  EXPECT_EQ(entries, 2u);
  EXPECT_EQ(ReadText(out / "notes.txt"), "precious\n");
  EXPECT_EQ(ReadText(out / "images" / "a.png"), "not really a png");
  for (const fs::directory_entry& e : fs::directory_iterator(dir_)) {
    const std::string name = e.path().filename().string();
    EXPECT_TRUE(name == "out" || name.rfind("out", 0) != 0) << "left behind: " << e.path();
  }
}

TEST_F(Cli, OutputPathIsAFile) {
  WriteText(dir_ / "out", "a file\n");
  const CommandResult r = RunBadInput("synth " + Out() + " --sets calibration --quiet");
  EXPECT_TRUE(Contains(r.err, "out: exists and is not a folder")) << r.err;
  EXPECT_EQ(ReadText(dir_ / "out"), "a file\n");
}

TEST_F(Cli, RobotParamsWithMissingField) {
  Json robot = RobotA();
  robot["camera"].erase("fy");
  const std::string file = WriteJson("missing.params.json", robot);
  const std::string err = ExpectBadInput("synth " + Out() + " --robot " + ShellQuote(file) + " --sets scan --quiet");
  EXPECT_TRUE(Contains(err, file + ": camera.fy: missing required field")) << err;
}

TEST_F(Cli, RobotParamsWithNonFiniteValue) {
  // JSON has no infinity: 1e999 overflows a double, which the JSON reader
  // rejects while parsing (so the message names the file, not the field).
  Json robot = RobotA();
  robot["camera"]["fx"] = 123456.5;
  std::string text = robot.dump(2);
  text.replace(text.find("123456.5"), 8, "1e999");
  WriteText(dir_ / "inf.params.json", text);
  const std::string file = Path("inf.params.json");
  std::string err = ExpectBadInput("synth " + Out() + " --robot " + ShellQuote(file) + " --sets scan --quiet");
  EXPECT_TRUE(Contains(err, file + ": invalid JSON: number overflow")) << err;
  EXPECT_TRUE(Contains(err, "1e999")) << err;

  // A NaN cannot be written in JSON at all: a literal NaN is a syntax error.
  text.replace(text.find("1e999"), 5, "NaN");
  WriteText(dir_ / "nan.params.json", text);
  const std::string nan_file = Path("nan.params.json");
  err = ExpectBadInput("synth " + Out() + " --robot " + ShellQuote(nan_file) + " --sets scan --quiet");
  EXPECT_TRUE(Contains(err, nan_file + ": invalid JSON: ")) << err;
}

TEST_F(Cli, RobotParamsWithPitchOutOfRange) {
  Json robot = RobotA();
  robot["heads"]["down"]["pitch_deg"] = 95;
  const std::string file = WriteJson("pitch.params.json", robot);
  const std::string err = ExpectBadInput("synth " + Out() + " --robot " + ShellQuote(file) + " --sets scan --quiet");
  EXPECT_TRUE(Contains(err, file + ": heads.down.pitch_deg: value 95 is outside [-89, 89]")) << err;
}

TEST_F(Cli, UnknownRobot) {
  const std::string robot = Path("rovio-z");
  const std::string err = ExpectBadInput("synth " + Out() + " --robot " + ShellQuote(robot) + " --sets scan --quiet");
  EXPECT_TRUE(Contains(err, robot + ": cannot open file")) << err;
}

TEST_F(Cli, BadSeed) {
  for (const char* seed : {"-1", "abc", "99999999999999999999"}) {
    const std::string err = ExpectBadInput("synth " + Out() + " --seed " + ShellQuote(seed) + " --sets scan --quiet");
    EXPECT_TRUE(Contains(err, "--seed: ")) << err;
  }
}

// --- A short successful render -------------------------------------------------------------------

TEST_F(Cli, CleanCalibrationSet) {
  const CommandResult r = Run("synth " + Out() + " --sets calibration --clean --quiet --seed 010");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err, "");  // --quiet
  EXPECT_TRUE(Contains(r.out, "calibration")) << r.out;
  const fs::path out = dir_ / "out";
  ASSERT_TRUE(fs::exists(out / "manifest.json"));
  ASSERT_TRUE(fs::exists(out / "robot_truth.params.json"));

  const Json truth = ReadJsonFile((out / "robot_truth.params.json").string());
  ASSERT_TRUE(truth["camera"]["distortion"].is_array());
  ASSERT_EQ(truth["camera"]["distortion"].size(), 5u);
  for (const Json& k : truth["camera"]["distortion"]) EXPECT_EQ(k.get<double>(), 0.0);
  EXPECT_EQ(truth["robot"], "rovio-a");
  EXPECT_EQ(truth["source"]["clean"], true);

  const Json manifest = ReadJsonFile((out / "manifest.json").string());
  EXPECT_EQ(manifest["format"], "rovio-dataset");
  EXPECT_EQ(manifest["generator"]["clean"], true);
  EXPECT_EQ(manifest["generator"]["seed"], 10);  // decimal, not octal
  ASSERT_EQ(manifest["frames"].size(), 56u);     // 28 distances x 2 heads
  for (const Json& frame : manifest["frames"]) {
    const std::string image = frame["image"].get<std::string>();
    EXPECT_EQ(image.substr(image.size() - 4), ".png") << image;  // --clean: PNG, no JPEG
    EXPECT_TRUE(fs::exists(out / image)) << image;
  }
  for (const fs::directory_entry& e : fs::directory_iterator(dir_)) {
    const std::string name = e.path().filename().string();
    EXPECT_TRUE(name == "out" || name.rfind("out", 0) != 0) << "left behind: " << e.path();
  }
}

}  // namespace
}  // namespace rovio
