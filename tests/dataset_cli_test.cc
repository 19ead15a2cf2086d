// `rovio dataset ...` run as a process: an import of LabelMe-labelled
// photographs of another size than the Rovio's, which `rovio dataset check`
// passes and `rovio train-colors` trains on; calibration frames from file
// names; bad input (one line, exit 2, nothing left behind); a broken dataset's
// every problem (exit 1); and --help.

#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "core/dataset.h"
#include "core/json_fields.h"
#include "tests/command_line_util.h"

namespace rovio {
namespace {

namespace fs = std::filesystem;

class DatasetCli : public CommandLineTest {
 protected:
  DatasetCli() : CommandLineTest("rovio_dataset_cli_test") {}

  std::string Path(const std::string& name) const { return (dir_ / name).string(); }

  // An 800x600 photograph: grey noisy floor, an orange cone (triangle), a green tag (rectangle),
  // with its LabelMe file beside it.
  void WriteLabelledPhoto(const std::string& stem, int shift) {
    cv::Mat image(600, 800, CV_8UC3, cv::Scalar(120, 120, 120));
    cv::Mat noise(image.size(), CV_8UC3);
    cv::randn(noise, cv::Scalar::all(0), cv::Scalar::all(6));
    const std::vector<cv::Point> cone = {{200 + shift, 150}, {300 + shift, 450}, {100 + shift, 450}};
    cv::fillPoly(image, std::vector<std::vector<cv::Point>>{cone}, cv::Scalar(20, 110, 240));
    cv::rectangle(image, cv::Rect(500, 100 + shift, 120, 90), cv::Scalar(60, 180, 40), cv::FILLED);
    image += noise;
    cv::imwrite(Path(stem + ".jpg"), image, {cv::IMWRITE_JPEG_QUALITY, 92});
    const Json shapes = Json::array(
        {{{"label", "cone"},
          {"shape_type", "polygon"},
          {"points", {{200 + shift, 150}, {300 + shift, 450}, {100 + shift, 450}}}},
         {{"label", "tag"}, {"shape_type", "rectangle"}, {"points", {{500, 100 + shift}, {620, 190 + shift}}}}});
    WriteText(dir_ / "labels" / (stem + ".json"),
              Json{{"shapes", shapes}, {"imagePath", stem + ".jpg"}, {"imageWidth", 800}, {"imageHeight", 600}}.dump());
  }
};

TEST_F(DatasetCli, ImportedPhotographsOfAnotherSizeCheckAndTrain) {
  fs::create_directories(dir_ / "labels");
  std::string images;
  for (int i = 0; i < 5; ++i) {
    WriteLabelledPhoto("photo_" + std::to_string(i), 20 * i);
    images.append(1, ' ').append(ShellQuote(Path("photo_" + std::to_string(i) + ".jpg")));
  }
  CommandResult r = Run("dataset import-colors" + images + " --labels " + ShellQuote(Path("labels")) + " --out " +
                        ShellQuote(Path("data")));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("5 colors frames from labelme labels"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("(4 train / 1 test)"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("import-colors: 5/5 images"), std::string::npos) << r.err;

  r = Run("dataset check " + ShellQuote(Path("data")) + " --quiet");
  EXPECT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("image sizes: 800x600 5"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("frames showing cone 5, tag 5"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("no problems"), std::string::npos) << r.out;

  // The colour training takes images of any size (the Rovio's parameter file is 640x480).
  const std::string params = (SourceDir() / "datasets/robots/rovio-a.params.json").string();
  r = Run("train-colors " + ShellQuote(Path("data")) + " --params " + ShellQuote(params) + " --out " +
          ShellQuote(Path("colors.params.json")) +
          " --features rgb --kernel linear --no-knn --folds 2 --c 1 --background-weight 1 --cap 300 --cv-cap 100 "
          "--quiet");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(ReadJsonFile(Path("colors.params.json")).contains("colors"));
}

TEST_F(DatasetCli, CalibrationFromNamesCoversBothHeads) {
  std::string images;
  for (const char* head : {"down", "up"}) {
    for (int cm : {30, 60, 90, 150}) {
      const std::string name = std::string(head) + "_" + std::to_string(cm) + "cm.png";
      cv::imwrite(Path(name), cv::Mat(480, 640, CV_8UC3, cv::Scalar(90, 90, 90)));
      images.append(1, ' ').append(ShellQuote(Path(name)));
    }
  }
  CommandResult r = Run("dataset import-calibration" + images + " --out " + ShellQuote(Path("cal")) +
                        " --from-names '{head}_{distance_cm}cm.png' --quiet");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("8 calibration frames (4 placements)"), std::string::npos) << r.out;
  EXPECT_TRUE(r.err.empty()) << r.err;
  r = Run("dataset check " + ShellQuote(Path("cal")));
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("down: 4 frames, 4 distances 0.30-1.50 m: enough"), std::string::npos) << r.out;
}

TEST_F(DatasetCli, BadInputIsOneLineAndLeavesNothing) {
  cv::imwrite(Path("a.png"), cv::Mat(48, 64, CV_8UC3, cv::Scalar(1, 2, 3)));
  WriteText(dir_ / "a.json", "{\"shapes\": [{\"label\": \"cone\", \"points\": [[1, 1], [9, 1], [9, \"x\"]]}]}");
  CommandResult r = RunBadInput("dataset import-colors " + ShellQuote(Path("a.png")) + " --labels " +
                                ShellQuote(Path("a.json")) + " --out " + ShellQuote(Path("out")));
  EXPECT_NE(r.err.find(Path("a.json") + ": shapes[0].points[2]: expected [x, y] numbers"), std::string::npos) << r.err;
  r = RunBadInput("dataset import-calibration " + ShellQuote(Path("a.png")) + " --out " + ShellQuote(Path("out")) +
                  " --from-names '{head}_{distance_cm}cm.png'");
  EXPECT_NE(r.err.find(Path("a.png") + ": --from-names: the file name does not match"), std::string::npos) << r.err;
  ExpectNothingNamed("out");
}

TEST_F(DatasetCli, CheckListsEveryProblemAndFails) {
  fs::create_directories(dir_ / "bad/images");
  cv::imwrite(Path("bad/images/x.png"), cv::Mat(48, 64, CV_8UC3, cv::Scalar(1, 2, 3)));
  WriteText(dir_ / "bad/manifest.json",
            Json{{"format", "rovio-dataset"},
                 {"version", 1},
                 {"name", "bad"},
                 {"frames",
                  {{{"id", "a"}, {"image", "images/x.png"}, {"set", "calibration"}, {"head", "sideways"}, {"step", 0}},
                   {{"id", "b"}, {"image", "images/none.png"}, {"set", "scan"}, {"head", "down"}}}}}
                .dump());
  const CommandResult r = Run("dataset check " + ShellQuote(Path("bad")));
  EXPECT_EQ(r.code, 1);
  for (const char* expected :
       {"frames[0].head: \"sideways\" is not allowed", "frames[0].distance_m: missing",
        "frames[1].image: file not found", "frames[1].station: missing", "frames[1].step: missing"}) {
    EXPECT_NE(r.out.find(expected), std::string::npos) << expected << "\n" << r.out;
  }
  EXPECT_NE(r.err.find("dataset check: 5 problems"), std::string::npos) << r.err;
}

TEST_F(DatasetCli, EverySubcommandHasHelp) {
  for (const char* sub : {"", " import-colors", " import-calibration", " check"}) {
    const CommandResult r = Run(std::string("dataset") + sub + " --help");
    EXPECT_EQ(r.code, 0) << sub;
    EXPECT_NE(r.out.find("Usage: rovio dataset"), std::string::npos) << r.out;
  }
}

}  // namespace
}  // namespace rovio
