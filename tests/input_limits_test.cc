// The limits of core/input_limits.h (docs/limits.md), on inputs generated here
// at test time (nothing big is committed): a tiny PNG or JPEG whose header
// claims 30000x30000, a manifest of a million frames, a CSV of ten million
// lines, JSON nested 100,000 deep, JSON above the size and value limits. Each
// is refused by the real reader with one InputError naming the file and the
// limit, and by the real binaries with exit code 2 and one stderr line.

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <filesystem>
#include <fstream>
#include <string>

#include "calib/points_csv.h"
#include "core/dataset.h"
#include "core/delimited_rows.h"
#include "core/input_limits.h"
#include "core/json_fields.h"
#include "datasets/calibration_import.h"
#include "datasets/photo_io.h"
#include "tests/command_line_util.h"

namespace rovio {
namespace {

namespace fs = std::filesystem;

// The InputError `read` throws ("" and a test failure when it throws none).
template <typename F>
std::string InputErrorOf(F&& read) {
  try {
    read();
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError";
  return "";
}

void Put32(std::string& out, uint32_t v) {
  for (int shift = 24; shift >= 0; shift -= 8) out += static_cast<char>((v >> shift) & 0xFF);
}

// A 33-byte PNG: the signature and an IHDR claiming width x height (8-bit RGB), nothing else.
std::string PngHeader(uint32_t width, uint32_t height) {
  std::string png("\x89PNG\r\n\x1a\n", 8);
  Put32(png, 13);
  png += "IHDR";
  Put32(png, width);
  Put32(png, height);
  png += std::string("\x08\x02\x00\x00\x00", 5);
  Put32(png, 0);  // CRC: never reached
  return png;
}

// A JPEG with an APP0 segment and a baseline SOF0 claiming width x height, then EOI.
std::string JpegHeader(uint16_t width, uint16_t height) {
  std::string jpeg("\xFF\xD8\xFF\xE0\x00\x10JFIF\x00\x01\x01\x00\x00\x01\x00\x01\x00\x00", 20);
  jpeg += std::string("\xFF\xC0\x00\x11\x08", 5);
  jpeg += static_cast<char>(height >> 8);
  jpeg += static_cast<char>(height & 0xFF);
  jpeg += static_cast<char>(width >> 8);
  jpeg += static_cast<char>(width & 0xFF);
  jpeg += std::string("\x03\x01\x22\x00\x02\x11\x01\x03\x11\x01\xFF\xD9", 12);
  return jpeg;
}

void ExpectNamesFileAndLimit(const std::string& message, const fs::path& file, const std::string& limit) {
  EXPECT_NE(message.find(file.string()), std::string::npos) << message;
  EXPECT_NE(message.find(limit), std::string::npos) << message;
  EXPECT_NE(message.find("core/input_limits.h"), std::string::npos) << message;
}

TEST(InputLimits, ImageHeadersAreReadWithoutDecoding) {
  ScopedTestFolder dir("input_limits");
  for (const char* ext : {".png", ".jpg"}) {
    std::vector<uchar> bytes;
    cv::imencode(ext, cv::Mat(37, 53, CV_8UC3, cv::Scalar(1, 2, 3)), bytes);
    const fs::path file = dir.path() / (std::string("small") + ext);
    WriteText(file, std::string(bytes.begin(), bytes.end()));
    const std::optional<ImageHeaderSize> size = ReadImageHeaderSize(file.string());
    ASSERT_TRUE(size) << ext;
    EXPECT_EQ(size->width, 53) << ext;
    EXPECT_EQ(size->height, 37) << ext;
    EXPECT_NO_THROW(CheckImageSizeLimit(file.string()));
  }
  WriteText(dir.path() / "text.png", "not an image");
  EXPECT_FALSE(ReadImageHeaderSize((dir.path() / "text.png").string()));
}

TEST(InputLimits, ImageOf30000x30000IsRefusedByEveryReader) {
  ScopedTestFolder dir("input_limits");
  const fs::path png = dir.path() / "huge.png", jpg = dir.path() / "huge.jpg";
  WriteText(png, PngHeader(30000, 30000));
  WriteText(jpg, JpegHeader(30000, 30000));
  for (const fs::path& file : {png, jpg}) {
    for (const std::string& message : {InputErrorOf([&] { ReadPhoto(file.string()); }),
                                       InputErrorOf([&] { ReadMaskImage(file.string()); })}) {
      ExpectNamesFileAndLimit(message, file, "16384");
      EXPECT_NE(message.find("30000x30000"), std::string::npos) << message;
    }
  }
  // As a dataset's frame and as a mask: LoadDataset refuses it from the header.
  WriteText(dir.path() / "manifest.json",
            R"({"format": "rovio-dataset", "version": 1, "name": "huge", "frames": [)"
            R"({"id": "a", "image": "huge.png", "set": "colors"}]})");
  const std::string message = InputErrorOf([&] { LoadDataset(dir.path().string()); });
  ExpectNamesFileAndLimit(message, png, "16384");
  std::cout << "[limit] " << message << "\n";
  // 16385 a side, or more pixels than 8192x8192 in a thin image, are refused too.
  WriteText(png, PngHeader(16385, 10));
  EXPECT_NE(InputErrorOf([&] { ReadPhoto(png.string()); }).find("16385x10"), std::string::npos);
  WriteText(png, PngHeader(16384, 8193));
  EXPECT_NE(InputErrorOf([&] { ReadPhoto(png.string()); }).find("16384x8193"), std::string::npos);
}

TEST(InputLimits, ManifestOfAMillionFrames) {
  ScopedTestFolder dir("input_limits");
  WriteText(dir.path() / "a.png", PngHeader(4, 4));
  const auto manifest = [&](size_t frames) {
    std::string text = R"({"format": "rovio-dataset", "version": 1, "name": "big", "frames": [)";
    text.reserve(frames * 48 + 100);
    for (size_t i = 0; i < frames; ++i) {
      text += (i ? ",{\"id\":\"f" : "{\"id\":\"f") + std::to_string(i) + R"(","image":"a.png","set":"colors"})";
    }
    WriteText(dir.path() / "manifest.json", text + "]}");
  };
  const fs::path file = dir.path() / "manifest.json";
  manifest(1'000'000);
  std::string message = InputErrorOf([&] { LoadDataset(dir.path().string()); });
  ExpectNamesFileAndLimit(message, file, std::to_string(kMaxJsonValues));
  std::cout << "[limit] " << message << "\n";
  // Above the frame limit but within the JSON limits: the frame limit speaks.
  manifest(kMaxDatasetFrames + 1);
  message = InputErrorOf([&] { LoadDataset(dir.path().string()); });
  ExpectNamesFileAndLimit(message, file, std::to_string(kMaxDatasetFrames));
  EXPECT_NE(message.find("frames"), std::string::npos) << message;
  std::cout << "[limit] " << message << "\n";
}

TEST(InputLimits, CsvOfTenMillionLines) {
  ScopedTestFolder dir("input_limits");
  const fs::path csv = dir.path() / "points.csv";
  {
    // Ten million lines in one big buffer: 0.3 s, 80 MB.
    std::string chunk;
    for (int i = 0; i < 100'000; ++i) chunk += "0.5,down,200\n";  // 13 bytes a line
    std::ofstream out(csv, std::ios::binary);
    for (int i = 0; i < 100; ++i) out.write(chunk.data(), static_cast<std::streamsize>(chunk.size()));
  }
  ASSERT_EQ(fs::file_size(csv), 130'000'000u);
  ExpectNamesFileAndLimit(InputErrorOf([&] { ReadPointsCsv(csv.string()); }), csv, std::to_string(kMaxTableBytes));
  const std::string table = InputErrorOf([&] { ReadCalibrationTable(csv.string()); });
  ExpectNamesFileAndLimit(table, csv, std::to_string(kMaxTableBytes));
  std::cout << "[limit] " << table << "\n";
  // Within the byte limit, one row too many; and a row of too many fields.
  std::string rows;
  for (size_t i = 0; i <= kMaxTableRows; ++i) rows += "0.5,down,200\n";
  std::string message = InputErrorOf([&] { ParsePointsCsv(rows, "rows.csv"); });
  EXPECT_NE(message.find("rows.csv: line " + std::to_string(kMaxTableRows + 1)), std::string::npos) << message;
  EXPECT_NE(message.find(std::to_string(kMaxTableRows)), std::string::npos) << message;
  message = InputErrorOf([&] { ParsePointsCsv(std::string(100'000, ','), "wide.csv"); });
  EXPECT_NE(message.find("wide.csv: line 1"), std::string::npos) << message;
  EXPECT_NE(message.find(std::to_string(kMaxTableFields)), std::string::npos) << message;
}

TEST(InputLimits, JsonNested100000Deep) {
  ScopedTestFolder dir("input_limits");
  const fs::path file = dir.path() / "deep.json";
  WriteText(file, std::string(100'000, '[') + std::string(100'000, ']'));
  std::string message = InputErrorOf([&] { ReadJsonFile(file.string()); });
  ExpectNamesFileAndLimit(message, file, std::to_string(kMaxJsonDepth));
  std::cout << "[limit] " << message << "\n";
  std::string objects;
  for (int i = 0; i < 100'000; ++i) objects += "{\"a\":";
  objects += "1" + std::string(100'000, '}');
  EXPECT_NE(InputErrorOf([&] { ParseJsonText(objects, "objects.json"); }).find("objects.json"), std::string::npos);
  // Exactly at the limit it parses (and copies, and dumps).
  const Json ok = ParseJsonText(std::string(kMaxJsonDepth, '[') + std::string(kMaxJsonDepth, ']'), "ok.json");
  const Json copy = ok;
  EXPECT_EQ(copy.dump().size(), 2u * kMaxJsonDepth);
}

TEST(InputLimits, JsonAboveSizeAndValueLimits) {
  ScopedTestFolder dir("input_limits");
  const fs::path big = dir.path() / "big.json";
  {
    std::ofstream out(big, std::ios::binary);
    const std::string spaces(1 << 20, ' ');
    for (size_t i = 0; i <= kMaxJsonBytes >> 20; ++i) out.write(spaces.data(), static_cast<std::streamsize>(spaces.size()));
    out << "{}";
  }
  ExpectNamesFileAndLimit(InputErrorOf([&] { ReadJsonFile(big.string()); }), big, std::to_string(kMaxJsonBytes));
  std::string values = "[0";
  for (size_t i = 0; i < kMaxJsonValues; ++i) values += ",0";
  const fs::path many = dir.path() / "many.json";
  WriteText(many, values + "]");
  ExpectNamesFileAndLimit(InputErrorOf([&] { ReadJsonFile(many.string()); }), many, std::to_string(kMaxJsonValues));
}

// The real binaries: exit 2 and one line on stderr naming the file and the limit.
class InputLimitsCli : public CommandLineTest {
 protected:
  InputLimitsCli() : CommandLineTest("input_limits_cli") {}
};

TEST_F(InputLimitsCli, BinariesRefuseOversizedInputs) {
  // fit-curve with a CSV of ten million lines.
  {
    std::string chunk;
    for (int i = 0; i < 100'000; ++i) chunk += "1.5,2.5\n";
    std::ofstream out(dir_ / "xy.csv", std::ios::binary);
    for (int i = 0; i < 100; ++i) out.write(chunk.data(), static_cast<std::streamsize>(chunk.size()));
  }
  CommandResult r = RunBadInput("fit-curve " + ShellQuote((dir_ / "xy.csv").string()) + " --model exp1");
  EXPECT_NE(r.err.find(std::to_string(kMaxTableBytes)), std::string::npos) << r.err;
  EXPECT_NE(r.err.find((dir_ / "xy.csv").string()), std::string::npos) << r.err;  // checked by size, before reading

  // The readers of a user's photographs outside a dataset: intrinsics and classify.
  WriteText(dir_ / "big.png", PngHeader(30000, 30000));
  const std::string big = ShellQuote((dir_ / "big.png").string());
  for (const std::string& command :
       {"intrinsics --board 9x6 --square 0.025 --out " + ShellQuote((dir_ / "cam.json").string()) + " " + big,
        "classify --params " + ShellQuote((SourceDir() / "tests/data/params-example/example.params.json").string()) +
            " --out " + ShellQuote((dir_ / "classified").string()) + " " + big}) {
    r = RunBadInput(command);
    EXPECT_NE(r.err.find("big.png"), std::string::npos) << command << ": " << r.err;
    EXPECT_NE(r.err.find("30000x30000"), std::string::npos) << command << ": " << r.err;
  }
  EXPECT_FALSE(fs::exists(dir_ / "cam.json"));
  EXPECT_FALSE(fs::exists(dir_ / "classified"));

  // rovio-mapper with a parameter file nested 100,000 deep.
  WriteText(dir_ / "deep.json", std::string(100'000, '[') + std::string(100'000, ']'));
  const std::string mapper = ShellQuote(AppBinary("rovio-mapper").string());
  const std::string deep = ShellQuote((dir_ / "deep.json").string());
  const int code = std::system((mapper + " --params " + deep + " --scan " + ShellQuote(dir_.string()) + " --out " +
                                ShellQuote((dir_ / "map").string()) + " >/dev/null 2>" +
                                ShellQuote((dir_ / "mapper.err").string()))
                                   .c_str());
  EXPECT_EQ(WIFEXITED(code) ? WEXITSTATUS(code) : -1, 2);
  const std::string err = ReadText(dir_ / "mapper.err");
  EXPECT_EQ(LineCount(err), 1u) << err;
  EXPECT_NE(err.find((dir_ / "deep.json").string()), std::string::npos) << err;
  EXPECT_NE(err.find(std::to_string(kMaxJsonDepth)), std::string::npos) << err;
  std::cout << "[stderr] " << err;

  // dataset import-calibration with a photograph whose header claims 30000x30000.
  WriteText(dir_ / "down_50cm.png", PngHeader(30000, 30000));
  r = RunBadInput("dataset import-calibration " + ShellQuote((dir_ / "down_50cm.png").string()) + " --out " +
                  ShellQuote((dir_ / "ds").string()) + " --from-names '{head}_{distance_cm}cm.png'");
  EXPECT_NE(r.err.find("down_50cm.png"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("30000x30000"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "ds" / "manifest.json"));
}

}  // namespace
}  // namespace rovio
