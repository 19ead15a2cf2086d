// Importing real material (datasets/): LabelMe and COCO labels drawn by hand
// rasterise to masks whose pixel counts are the polygons' areas; COCO RLE
// (uncompressed and pycocotools' compressed strings) decodes to masks built by
// hand; mask folders (a JPEG mask warns); `--split auto`; calibration frames
// from file names and from a table; `dataset check` reports every problem at
// once; 16-bit grey PNGs, a 4000x3000 photograph and EXIF orientation.

#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "core/dataset.h"
#include "core/json_fields.h"
#include "datasets/calibration_import.h"
#include "datasets/coco_rle.h"
#include "datasets/color_import.h"
#include "datasets/dataset_check.h"
#include "datasets/photo_io.h"
#include "tests/command_line_util.h"
#include "tests/test_util.h"

namespace rovio {
namespace {

namespace fs = std::filesystem;

// The areas of the hand-drawn shapes, worked out by hand with the shoelace formula.
constexpr double kTriangleArea = 5300.0;   // (20,20) (120,30) (60,130): |20(30-130) + 120(130-20) + 60(20-30)| / 2
constexpr double kRectangleArea = 2400.0;  // (130,20)-(190,60): 60 x 40
constexpr double kLShapeArea = 4500.0;     // 90 x 30 + 30 x 60

class DatasetImport : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = FreshTestFolder("rovio_dataset_import_test"); }
  void TearDown() override { fs::remove_all(dir_); }

  std::string Path(const std::string& name) const { return (dir_ / name).string(); }

  std::string WriteImage(const std::string& name, cv::Size size, cv::Scalar colour = {40, 90, 200}) {
    cv::imwrite(Path(name), cv::Mat(size, CV_8UC3, colour));
    return Path(name);
  }

  std::string WriteJson(const std::string& name, const Json& json) {
    WriteText(dir_ / name, json.dump(1));
    return Path(name);
  }

  // Pixels set in a dataset's mask of `frame` and `cls`.
  static int MaskPixels(const Dataset& dataset, const std::string& frame, const std::string& cls) {
    for (const Frame& f : dataset.frames) {
      if (f.id != frame) continue;
      const cv::Mat mask = cv::imread(dataset.PathOf(f.masks.at(cls)), cv::IMREAD_UNCHANGED);
      EXPECT_EQ(mask.type(), CV_8UC1);
      EXPECT_EQ(cv::countNonZero((mask != 0) & (mask != 255)), 0) << "mask not 0/255";
      return cv::countNonZero(mask);
    }
    ADD_FAILURE() << "no frame " << frame;
    return -1;
  }

  ColorImportSummary Import(const std::vector<std::string>& images, const std::string& labels,
                            std::vector<std::string>* warnings = nullptr) {
    ColorImportOptions options;
    options.images = images;
    options.labels = labels;
    options.out = Path("out");
    options.warn = [warnings](const std::string& line) {
      if (warnings) warnings->push_back(line);
    };
    return ImportColors(options);
  }

  fs::path dir_;
};

Json LabelmeFile(const std::string& image, int width, int height, const std::vector<Json>& shapes) {
  return {{"version", "5.2.1"},   {"flags", Json::object()}, {"shapes", Json(shapes)}, {"imagePath", image},
          {"imageData", nullptr}, {"imageHeight", height},   {"imageWidth", width}};
}

Json Shape(const std::string& label, const std::string& type, const Json& points) {
  return {{"label", label}, {"points", points}, {"group_id", nullptr}, {"shape_type", type}, {"flags", Json::object()}};
}

TEST_F(DatasetImport, LabelmeMasksHaveThePolygonsAreas) {
  const std::string a = WriteImage("a.png", {200, 150}), b = WriteImage("b.png", {160, 120});
  fs::create_directories(dir_ / "labels");
  WriteJson("labels/a.json",
            LabelmeFile("..\\photos\\a.png", 200, 150,
                        {Shape("cone", "polygon", {{20, 20}, {120, 30}, {60, 130}}),
                         Shape("tag", "rectangle", {{190, 60}, {130, 20}}), Shape("cone", "line", {{0, 0}, {5, 5}})}));
  WriteJson("labels/b.json",
            LabelmeFile("b.png", 160, 120,
                        {Shape("cone", "polygon", {{10, 10}, {100, 10}, {100, 40}, {40, 40}, {40, 100}, {10, 100}})}));
  std::vector<std::string> warnings;
  const ColorImportSummary s = Import({a, b}, Path("labels"), &warnings);
  EXPECT_EQ(s.format, "labelme");
  EXPECT_EQ(s.classes, (std::vector<std::string>{"cone", "tag"}));
  const Dataset d = LoadDataset(Path("out"));
  ASSERT_EQ(d.frames.size(), 2u);
  EXPECT_NEAR(MaskPixels(d, "a", "cone"), kTriangleArea, 0.01 * kTriangleArea);
  EXPECT_NEAR(MaskPixels(d, "a", "tag"), kRectangleArea, 0.01 * kRectangleArea);
  EXPECT_NEAR(MaskPixels(d, "b", "cone"), kLShapeArea, 0.01 * kLShapeArea);
  EXPECT_EQ(MaskPixels(d, "b", "tag"), 0);  // every frame has every class
  ASSERT_EQ(warnings.size(), 1u);           // the line shape, skipped
  EXPECT_NE(warnings[0].find("line (1 shape)"), std::string::npos) << warnings[0];
}

TEST_F(DatasetImport, CocoPolygonsAndRleHaveTheirAreas) {
  const std::string a = WriteImage("a.jpg", {200, 150}), b = WriteImage("b.jpg", {160, 120});
  // b's tag: an uncompressed RLE of 160x120 (h 120): 20 columns x 30 rows from (100, 50).
  Json counts = Json::array();
  int64_t zeros = 100 * 120 + 50;
  for (int c = 0; c < 20; ++c) {
    counts.push_back(zeros);
    counts.push_back(30);
    zeros = 120 - 30;
  }
  counts.push_back(120 * 160 - (100 * 120 + 50) - 19 * 120 - 30);
  const Json coco = {
      {"images",
       {{{"id", 1}, {"file_name", "frames/a.jpg"}, {"width", 200}, {"height", 150}},
        {{"id", 2}, {"file_name", "b.jpg"}, {"width", 160}, {"height", 120}}}},
      {"categories", {{{"id", 1}, {"name", "cone"}}, {{"id", 2}, {"name", "tag"}}, {{"id", 3}, {"name", "chair"}}}},
      {"annotations",
       {{{"id", 1},
         {"image_id", 1},
         {"category_id", 1},
         {"iscrowd", 0},
         {"segmentation", {{20, 20, 120, 30, 60, 130}}}},
        {{"id", 2},
         {"image_id", 1},
         {"category_id", 2},
         {"iscrowd", 0},
         {"segmentation", {{130, 20, 190, 20, 190, 60, 130, 60}}}},
        {{"id", 3},
         {"image_id", 2},
         {"category_id", 1},
         {"iscrowd", 0},
         {"segmentation", {{10, 10, 100, 10, 100, 40, 40, 40, 40, 100, 10, 100}}}},
        {{"id", 4},
         {"image_id", 2},
         {"category_id", 2},
         {"iscrowd", 1},
         {"segmentation", {{"counts", counts}, {"size", {120, 160}}}}},
        {{"id", 5}, {"image_id", 2}, {"category_id", 3}, {"iscrowd", 0}, {"segmentation", {{0, 0, 5, 0, 5, 5}}}}}}};
  ColorImportOptions options;
  options.images = {a, b};
  options.labels = WriteJson("instances_default.json", coco);
  options.out = Path("out");
  options.classes = {"tag", "cone"};
  std::vector<std::string> warnings;
  options.warn = [&](const std::string& line) { warnings.push_back(line); };
  EXPECT_EQ(ImportColors(options).format, "coco");
  const Dataset d = LoadDataset(Path("out"));
  EXPECT_NEAR(MaskPixels(d, "a", "cone"), kTriangleArea, 0.01 * kTriangleArea);
  EXPECT_NEAR(MaskPixels(d, "a", "tag"), kRectangleArea, 0.01 * kRectangleArea);
  EXPECT_NEAR(MaskPixels(d, "b", "cone"), kLShapeArea, 0.01 * kLShapeArea);
  EXPECT_EQ(MaskPixels(d, "b", "tag"), 20 * 30);
  EXPECT_EQ(d.frames[0].masks.count("chair"), 0u);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("chair (1 region)"), std::string::npos) << warnings[0];
  // The RLE's rectangle is where it was put (column-major order).
  const cv::Mat tag = cv::imread(d.PathOf(d.frames[1].masks.at("tag")), cv::IMREAD_GRAYSCALE);
  EXPECT_EQ(cv::countNonZero(tag(cv::Rect(100, 50, 20, 30))), 600);
}

TEST(CocoRle, UncompressedCountsAreColumnMajor) {
  // 3x3, counts 1 0, 2 ones, 3 zeros, 1 one, 2 zeros: pixels 1, 2 (column 0, rows 1-2) and 6 (column 2, row 0).
  const cv::Mat mask = RleToMask({1, 2, 3, 1, 2}, 3, 3, "f", "counts");
  const cv::Mat expected = (cv::Mat_<uint8_t>(3, 3) << 0, 0, 255, 255, 0, 0, 255, 0, 0);
  EXPECT_EQ(cv::countNonZero(mask != expected), 0) << mask;
  EXPECT_THROW(RleToMask({1, 2, 3}, 3, 3, "f", "counts"), InputError);      // 6 of 9 pixels
  EXPECT_THROW(RleToMask({1, 2, 3, 9}, 3, 3, "f", "counts"), InputError);   // too many
  EXPECT_THROW(RleToMask({1, -2, 3, 7}, 3, 3, "f", "counts"), InputError);  // negative
}

TEST(CocoRle, CompressedStringsDecodeAsPycocotools) {
  // Worked out by hand with maskApi.c's rleToString: counts after the second are
  // stored as differences from the count two before (1 - 2 = -1 and 2 - 3 = -1:
  // 31 with the sign bit, 'O'); 23 = 'g' '0' (5 bits 23 with the continuation
  // bit, then 0); 77 = ']' '2' (13 + continuation, then 2: 13 + 2 * 32).
  EXPECT_EQ(DecodeRleString("123OO", "f", "counts"), (std::vector<int64_t>{1, 2, 3, 1, 2}));
  EXPECT_EQ(DecodeRleString("g0]2", "f", "counts"), (std::vector<int64_t>{23, 77}));
  const cv::Mat mask = RleToMask(DecodeRleString("g0]2", "f", "counts"), 10, 10, "f", "counts");
  cv::Mat expected = cv::Mat::zeros(10, 10, CV_8UC1);
  for (int i = 23; i < 100; ++i) expected.at<uint8_t>(i % 10, i / 10) = 255;  // from column 2, row 3 on
  EXPECT_EQ(cv::countNonZero(mask != expected), 0);
  EXPECT_THROW(DecodeRleString("g", "f", "counts"), InputError);  // ends inside a count
  EXPECT_THROW(DecodeRleString("1 2", "f", "counts"), InputError);
}

TEST_F(DatasetImport, MaskFolderWithAJpegMaskWarns) {
  const std::string a = WriteImage("a.png", {64, 48}), b = WriteImage("b.png", {64, 48});
  fs::create_directories(dir_ / "masks");
  cv::Mat mask = cv::Mat::zeros(48, 64, CV_8UC1);
  mask(cv::Rect(10, 10, 20, 16)).setTo(255);
  cv::imwrite(Path("masks/a.cone.png"), mask);
  cv::imwrite(Path("masks/b.cone.jpg"), mask, {cv::IMWRITE_JPEG_QUALITY, 70});
  std::vector<std::string> warnings;
  EXPECT_EQ(Import({a, b}, Path("masks"), &warnings).format, "masks");
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("thresholded at 128"), std::string::npos) << warnings[0];
  EXPECT_NE(warnings[0].find("b.cone.jpg"), std::string::npos) << warnings[0];
  const Dataset d = LoadDataset(Path("out"));
  EXPECT_EQ(MaskPixels(d, "a", "cone"), 320);
  EXPECT_NEAR(MaskPixels(d, "b", "cone"), 320, 8);
}

TEST(SplitAuto, HoldsOutEveryFifthBalancedByClass) {
  std::vector<std::string> ids;
  std::vector<std::set<std::string>> present;
  for (int i = 0; i < 10; ++i) {  // interleaved: the split must not follow the order given
    ids.push_back("cone_" + std::to_string(i));
    present.push_back({"cone"});
    ids.push_back("both_" + std::to_string(i));
    present.push_back({"cone", "tag"});
  }
  const std::vector<bool> test = HoldOutEveryFifth(ids, present);
  int cone_only = 0, both = 0;
  for (size_t i = 0; i < ids.size(); ++i) {
    if (test[i]) (present[i].size() == 1 ? cone_only : both)++;
  }
  EXPECT_EQ(cone_only, 2);
  EXPECT_EQ(both, 2);
  // Deterministic: the same ids and labels in another order give the same split.
  std::vector<std::string> reversed_ids(ids.rbegin(), ids.rend());
  std::vector<std::set<std::string>> reversed_present(present.rbegin(), present.rend());
  const std::vector<bool> again = HoldOutEveryFifth(reversed_ids, reversed_present);
  for (size_t i = 0; i < ids.size(); ++i) EXPECT_EQ(again[ids.size() - 1 - i], test[i]) << ids[i];
  // The only image of a class stays in training.
  EXPECT_EQ(HoldOutEveryFifth({"a", "b", "c", "d", "e"}, {{"x"}, {"x"}, {"x"}, {"x"}, {"y"}}),
            (std::vector<bool>{false, false, false, true, false}));
}

TEST_F(DatasetImport, CalibrationFromNames) {
  std::vector<std::string> images;
  for (const char* name : {"down_30cm.png", "up_30cm.png", "down_45.5cm.png", "UP_45.5CM.PNG", "down_120cm.png"}) {
    images.push_back(WriteImage(name, {64, 48}));
  }
  CalibrationImportOptions options;
  options.images = images;
  options.out = Path("out");
  options.from_names = "{head}_{distance_cm}cm.png";
  const CalibrationImportSummary s = ImportCalibration(options);
  EXPECT_EQ(s.frames, 5);
  EXPECT_EQ(s.placements, 3);
  const Dataset d = LoadDataset(Path("out"));
  ASSERT_EQ(d.frames.size(), 5u);
  std::map<std::string, const Frame*> by_id;
  for (const Frame& f : d.frames) by_id[f.id] = &f;
  EXPECT_EQ(by_id.at("UP_45.5CM")->head, Head::kUp);
  EXPECT_DOUBLE_EQ(*by_id.at("UP_45.5CM")->distance_m, 0.455);
  EXPECT_EQ(by_id.at("UP_45.5CM")->step, by_id.at("down_45.5cm")->step);  // one placement
  EXPECT_NE(by_id.at("up_30cm")->step, by_id.at("down_45.5cm")->step);
  EXPECT_DOUBLE_EQ(*by_id.at("down_120cm")->distance_m, 1.2);
  EXPECT_EQ(by_id.at("down_120cm")->set, "calibration");

  // Inches, an obstacle, a wildcard; a name that does not match names the file.
  const NamePattern inches("IMG_*_{obstacle}_{head}_{distance_in}in");
  const CalibrationLabel l = inches.Match(Path("IMG_0042_box_down_24in.jpeg"));
  EXPECT_EQ(l.head, Head::kDown);
  EXPECT_DOUBLE_EQ(l.distance_m, 24 * 0.0254);
  EXPECT_EQ(l.obstacle, "box");
  const InputError e = ThrowsInputError([&] { inches.Match(Path("IMG_0042_box_left_24in.jpeg")); });
  EXPECT_EQ(e.file(), Path("IMG_0042_box_left_24in.jpeg"));
  EXPECT_THROW(NamePattern("{head}_{range}.png"), InputError);   // unknown field
  EXPECT_THROW(NamePattern("{distance_cm}cm.png"), InputError);  // no head
}

TEST_F(DatasetImport, CalibrationFromATable) {
  fs::create_directories(dir_ / "photos");
  WriteImage("photos/p1.png", {64, 48});
  WriteImage("photos/p2.png", {64, 48});
  WriteImage("photos/p3.png", {64, 48});
  WriteText(dir_ / "photos/table.csv",
            "\xEF\xBB\xBFimage,head,distance_m,obstacle\n# measured with a tape\n\np1.png,down,0.30,box\n"
            "p2.png\tup\t0.30\tbox\np3.png  down  0.9\n");
  CalibrationImportOptions options;
  options.out = Path("out");
  options.table = Path("photos/table.csv");
  EXPECT_EQ(ImportCalibration(options).frames, 3);
  const Dataset d = LoadDataset(Path("out"));
  ASSERT_EQ(d.frames.size(), 3u);
  EXPECT_EQ(d.frames[0].step, d.frames[1].step);  // p1 and p2: one placement, both heads
  EXPECT_EQ(d.frames[1].obstacle, "box");
  EXPECT_FALSE(d.frames[2].obstacle.has_value());
  // A bad row names the table, the line and the field; nothing is written.
  WriteText(dir_ / "photos/bad.csv", "p1.png,down,0.30\np2.png,up,far\n");
  options.table = Path("photos/bad.csv");
  options.out = Path("out2");
  const InputError e = ThrowsInputError([&] { ImportCalibration(options); });
  EXPECT_EQ(e.file(), Path("photos/bad.csv"));
  EXPECT_EQ(e.field(), "line 2: distance_m");
  EXPECT_FALSE(fs::exists(Path("out2")));
}

TEST_F(DatasetImport, CheckReportsEveryProblemAtOnce) {
  fs::create_directories(dir_ / "set/images");
  fs::create_directories(dir_ / "set/masks");
  cv::imwrite(Path("set/images/c1.png"), cv::Mat(48, 64, CV_8UC3, cv::Scalar(1, 2, 3)));
  cv::imwrite(Path("set/images/c2.png"), cv::Mat(48, 64, CV_8UC3, cv::Scalar(1, 2, 3)));
  WriteText(dir_ / "set/images/broken.png", "not a PNG");
  cv::imwrite(Path("set/masks/c1.cone.png"), cv::Mat(40, 64, CV_8UC1, cv::Scalar(255)));  // wrong size
  cv::imwrite(Path("set/masks/c2.cone.png"), cv::Mat(48, 64, CV_8UC1, cv::Scalar(128)));  // not 0/255
  const Json manifest = {
      {"format", "rovio-dataset"},
      {"version", 1},
      {"name", "bad"},
      {"frames",
       {{{"id", "c1"}, {"image", "images/c1.png"}, {"set", "colors"}, {"masks", {{"cone", "masks/c1.cone.png"}}}},
        {{"id", "c2"}, {"image", "images/c2.png"}, {"set", "colors"}, {"masks", {{"cone", "masks/c2.cone.png"}}}},
        {{"id", "cal"}, {"image", "images/c1.png"}, {"set", "calibration"}, {"step", 0}},
        {{"id", "c1"}, {"image", "images/missing.png"}, {"set", "colors"}, {"masks", {{"cone", "masks/c1.cone.png"}}}},
        {{"id", "b"}, {"image", "images/broken.png"}, {"set", "chessboard"}}}}};
  WriteJson("set/manifest.json", manifest);
  const DatasetCheckResult r = CheckDataset(Path("set"));
  std::string all;
  for (const DatasetProblem& p : r.problems) all += p.Line() + "\n";
  const std::string m = Path("set/manifest.json");
  for (const std::string& expected :
       {Path("set/masks/c1.cone.png") + ": frames[0].masks.cone: mask is 64x40 but its image is 64x48",
        Path("set/masks/c2.cone.png") + ": frames[1].masks.cone: 3072 pixels are neither 0 nor 255",
        m + ": frames[2].head: missing required field", m + ": frames[2].distance_m: missing required field",
        m + ": frames[3].image: file not found", m + ": frames[3].id: duplicate frame id \"c1\"",
        Path("set/images/broken.png") + ": frames[4].image: cannot read image"}) {
    EXPECT_NE(all.find(expected), std::string::npos) << "missing: " << expected << "\nin:\n" << all;
  }
  EXPECT_NE(r.summary.find("colors: 3 frames"), std::string::npos) << r.summary;
  EXPECT_NE(r.summary.find("down: 0 frames, 0 distances: too few"), std::string::npos) << r.summary;
  EXPECT_NE(r.summary.find("64x48 3"), std::string::npos) << r.summary;
}

TEST_F(DatasetImport, SixteenBitGreyPngBecomesEightBitColourWithANote) {
  cv::Mat grey(30, 40, CV_16UC1, cv::Scalar(65535));
  grey(cv::Rect(0, 0, 20, 30)).setTo(32896);  // 128 * 257
  cv::imwrite(Path("deep.png"), grey);
  const Photo photo = ReadPhoto(Path("deep.png"));
  ASSERT_EQ(photo.bgr.type(), CV_8UC3);
  EXPECT_EQ(photo.bgr.at<cv::Vec3b>(5, 5), cv::Vec3b(128, 128, 128));
  EXPECT_EQ(photo.bgr.at<cv::Vec3b>(5, 30), cv::Vec3b(255, 255, 255));
  EXPECT_EQ(photo.note, "16-bit grey image converted to 8-bit colour");
  EXPECT_FALSE(CopyableAsIs(Path("deep.png"), photo));
  cv::imwrite(Path("grey8.png"), cv::Mat(30, 40, CV_8UC1, cv::Scalar(7)));
  EXPECT_EQ(ReadPhoto(Path("grey8.png")).note, "8-bit grey image converted to 8-bit colour");
}

TEST_F(DatasetImport, LargePhotographImportsAtItsSize) {
  const std::string big = Path("phone.jpg");
  cv::imwrite(big, cv::Mat(3000, 4000, CV_8UC3, cv::Scalar(30, 60, 90)));
  WriteJson("phone.json",
            LabelmeFile("phone.jpg", 4000, 3000, {Shape("cone", "rectangle", {{1000, 1000}, {1500, 1800}})}));
  Import({big}, Path("phone.json"));
  const Dataset d = LoadDataset(Path("out"));
  EXPECT_EQ(d.frames[0].image, "images/phone.jpg");  // copied, not re-encoded
  EXPECT_EQ(MaskPixels(d, "phone", "cone"), 500 * 800);
  EXPECT_TRUE(CheckDataset(Path("out")).problems.empty());
}

// A JPEG with an EXIF APP1 segment holding only the orientation tag, written byte by byte.
std::string JpegWithOrientation(const cv::Mat& image, int orientation) {
  std::vector<uchar> jpeg;
  cv::imencode(".jpg", image, jpeg, {cv::IMWRITE_JPEG_QUALITY, 95});
  const std::string tiff = std::string("MM\x00\x2A\x00\x00\x00\x08", 8) +        // big-endian, first IFD at 8
                           std::string("\x00\x01", 2) +                          // one entry
                           std::string("\x01\x12\x00\x03\x00\x00\x00\x01", 8) +  // orientation, SHORT, count 1
                           std::string(1, '\0') + std::string(1, static_cast<char>(orientation)) +
                           std::string("\x00\x00", 2) + std::string("\x00\x00\x00\x00", 4);  // no next IFD
  const std::string payload = std::string("Exif\0\0", 6) + tiff;
  const size_t length = payload.size() + 2;
  const std::string app1 =
      std::string("\xFF\xE1", 2) + static_cast<char>(length >> 8) + static_cast<char>(length & 0xff) + payload;
  std::string bytes(jpeg.begin(), jpeg.end());
  return bytes.substr(0, 2) + app1 + bytes.substr(2);
}

TEST_F(DatasetImport, ExifOrientationIsHonoured) {
  cv::Mat image(20, 40, CV_8UC3, cv::Scalar(0, 0, 255));          // red ...
  image(cv::Rect(20, 0, 20, 20)).setTo(cv::Scalar(255, 0, 0));    // ... left, blue right
  WriteText(dir_ / "turned.jpg", JpegWithOrientation(image, 6));  // 6: turn 90 degrees clockwise to show
  EXPECT_EQ(JpegExifOrientation(ReadText(dir_ / "turned.jpg")), 6);
  const Photo photo = ReadPhoto(Path("turned.jpg"));
  EXPECT_EQ(photo.orientation, 6);
  ASSERT_EQ(photo.bgr.size(), cv::Size(20, 40));
  const cv::Vec3b top = photo.bgr.at<cv::Vec3b>(5, 10), bottom = photo.bgr.at<cv::Vec3b>(35, 10);
  EXPECT_GT(top[2], 200);  // the left (red) is now on top
  EXPECT_GT(bottom[0], 200);
  // Imported upright, as a PNG; labels drawn on the upright image fit it.
  WriteJson("turned.json", LabelmeFile("turned.jpg", 20, 40, {Shape("cone", "rectangle", {{0, 0}, {20, 20}})}));
  Import({Path("turned.jpg")}, Path("turned.json"));
  const Dataset d = LoadDataset(Path("out"));
  EXPECT_EQ(d.frames[0].image, "images/turned.png");
  EXPECT_EQ(cv::imread(d.PathOf(d.frames[0].image)).size(), cv::Size(20, 40));
  EXPECT_EQ(MaskPixels(d, "turned", "cone"), 400);
}

TEST_F(DatasetImport, BadLabelsNameTheFileAndLeaveNothing) {
  const std::string a = WriteImage("a.png", {200, 150});
  WriteJson("a.json", LabelmeFile("a.png", 150, 200, {Shape("cone", "polygon", {{1, 1}, {5, 1}})}));
  InputError e = ThrowsInputError([&] { Import({a}, Path("a.json")); });
  EXPECT_EQ(e.file(), Path("a.json"));
  EXPECT_EQ(e.field(), "shapes[0].points");
  WriteJson("a.json", LabelmeFile("a.png", 150, 200, {Shape("cone", "polygon", {{1, 1}, {5, 1}, {5, 5}})}));
  e = ThrowsInputError([&] { Import({a}, Path("a.json")); });
  EXPECT_NE(e.problem().find("drawn on a 150x200 image but"), std::string::npos) << e.what();
  EXPECT_FALSE(fs::exists(Path("out")));
  for (const fs::directory_entry& entry : fs::directory_iterator(dir_)) {
    EXPECT_EQ(entry.path().filename().string().find("out"), std::string::npos) << entry.path();
  }
}

}  // namespace
}  // namespace rovio
