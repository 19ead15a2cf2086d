// Hand-recorded calibration points (`distance_m,head,row[,row_up]`): what a
// well-formed file gives, and that every kind of bad line is one InputError
// naming the file, the line and the field.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "calib/points_csv.h"
#include "core/delimited_rows.h"
#include "tests/test_util.h"

namespace rovio {
namespace {

TEST(PointsCsvTest, ReadsPointsWithAndWithoutTheUpRow) {
  const std::vector<CalibrationPoint> points = ParsePointsCsv(
      "distance_m,head,row,row_up\n"
      "# the second paper's way: a tape measure and the edge image\n"
      "0.50,down,234.1,363.6\n"
      "\n"
      " 0.486 , up , 363.6 ,\n"
      "1.2,down,160.25,\n",
      "p.csv");
  ASSERT_EQ(points.size(), 3u);
  EXPECT_EQ(points[0].line, 3);
  EXPECT_EQ(points[0].distance_m, 0.50);
  EXPECT_EQ(points[0].head, Head::kDown);
  EXPECT_EQ(points[0].row_px, 234.1);
  ASSERT_TRUE(points[0].row_up_px.has_value());
  EXPECT_EQ(*points[0].row_up_px, 363.6);
  EXPECT_EQ(points[1].line, 5);
  EXPECT_EQ(points[1].head, Head::kUp);
  EXPECT_EQ(points[1].distance_m, 0.486);
  EXPECT_FALSE(points[1].row_up_px.has_value());
  EXPECT_FALSE(points[2].row_up_px.has_value());
  // The three-column header.
  EXPECT_EQ(ParsePointsCsv("distance_m,head,row\r\n0.3,down,312.5\r\n", "p.csv").size(), 1u);
}

TEST(PointsCsvTest, BadFilesNameTheLineAndTheField) {
  const auto error = [](const std::string& text) {
    return ThrowsInputError([&] { ParsePointsCsv(text, "p.csv"); });
  };
  // A header naming other columns: the header line itself is named.
  InputError e = error("row,head,distance_m\n0.5,down,234\n");
  EXPECT_EQ(e.file(), "p.csv");
  EXPECT_EQ(e.field(), "line 1");
  EXPECT_NE(e.problem().find("unknown header"), std::string::npos) << e.what();
  EXPECT_NE(error("").problem().find("the file is empty"), std::string::npos);
  EXPECT_NE(error("# only a comment\n\n").problem().find("the file is empty"), std::string::npos);
  EXPECT_EQ(error("distance_m,head,row\n").problem(), "no points after the header");
  // Without a header each line has 3 or 4 fields.
  EXPECT_EQ(error("0.5,down\n").field(), "line 1");
  // NaN and infinite values, anywhere.
  e = error("distance_m,head,row\n0.5,down,nan\n");
  EXPECT_EQ(e.field(), "line 2: row");
  EXPECT_NE(e.problem().find("NaN or infinite"), std::string::npos) << e.what();
  EXPECT_EQ(error("distance_m,head,row\ninf,down,200\n").field(), "line 2: distance_m");
  EXPECT_EQ(error("distance_m,head,row,row_up\n0.5,down,200,-Infinity\n").field(), "line 2: row_up");
  EXPECT_NE(error("distance_m,head,row\n0.5,down,1e999\n").problem().find("NaN or infinite"), std::string::npos);
  // Not numbers, wrong counts, bad heads, bad distances.
  EXPECT_EQ(error("distance_m,head,row\n0.5,down,20O\n").field(), "line 2: row");
  EXPECT_EQ(error("distance_m,head,row\n0.5,down\n").field(), "line 2");
  EXPECT_EQ(error("distance_m,head,row\n0.5,down,200,300\n").field(), "line 2");
  EXPECT_EQ(error("distance_m,head,row\n0.5,sideways,200\n").field(), "line 2: head");
  EXPECT_EQ(error("distance_m,head,row\n-0.5,down,200\n").field(), "line 2: distance_m");
  EXPECT_EQ(error("distance_m,head,row\n0,down,200\n").field(), "line 2: distance_m");
  EXPECT_EQ(error("distance_m,head,row,row_up\n0.5,up,200,300\n").field(), "line 2: row_up");
  EXPECT_EQ(error("distance_m,head,row\n0.5,down,\n").field(), "line 2: row");
}

TEST(PointsCsvTest, HeaderOptionalCommentsAndAnySeparator) {
  // As people write them: no header, a comment, a blank line, tabs, spaces, a byte-order mark.
  const std::vector<CalibrationPoint> points = ParsePointsCsv(
      "\xEF\xBB\xBF# tape measure, head down then up\n"
      "0.50,down,234.1,363.6\n"
      "\n"
      "0.486\tup\t363.6\n"
      "  1.2   down   160.25  \n",
      "p.csv");
  ASSERT_EQ(points.size(), 3u);
  EXPECT_EQ(points[0].line, 2);
  EXPECT_EQ(*points[0].row_up_px, 363.6);
  EXPECT_EQ(points[1].line, 4);
  EXPECT_EQ(points[1].head, Head::kUp);
  EXPECT_EQ(points[1].row_px, 363.6);
  EXPECT_EQ(points[2].distance_m, 1.2);
  EXPECT_EQ(points[2].row_px, 160.25);
  // A header separated by tabs.
  EXPECT_EQ(ParsePointsCsv("distance_m\thead\trow\n0.3\tdown\t312.5\n", "p.csv").size(), 1u);
  // Errors still name the line and the field, whatever the separator.
  const InputError e = ThrowsInputError([] { ParsePointsCsv("# c\n0.5 down 20O\n", "p.csv"); });
  EXPECT_EQ(e.field(), "line 2: row");
  EXPECT_EQ(e.problem(), "not a number: \"20O\"");
}

TEST(DelimitedRowsTest, SplitsAtCommasElseTabsElseSpaces) {
  const std::vector<DelimitedRow> rows = SplitDelimitedRows("a, b,,c\r\n#x\n\n d\t e f \ng   h\n");
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[0].line, 1);
  EXPECT_EQ(rows[0].fields, (std::vector<std::string>{"a", "b", "", "c"}));
  EXPECT_EQ(rows[1].line, 4);
  EXPECT_EQ(rows[1].fields, (std::vector<std::string>{"d", "e f"}));
  EXPECT_EQ(rows[2].fields, (std::vector<std::string>{"g", "h"}));
  EXPECT_TRUE(IsNumberField("-1.5e3"));
  EXPECT_FALSE(IsNumberField("x"));
  EXPECT_FALSE(IsNumberField(""));
}

TEST(PointsCsvTest, MissingFileNamesIt) {
  const std::string path = (std::filesystem::temp_directory_path() / "rovio_no_such_points.csv").string();
  std::filesystem::remove(path);
  EXPECT_EQ(ThrowsInputError([&] { ReadPointsCsv(path); }).file(), path);
}

}  // namespace
}  // namespace rovio
