#include "core/json_fields.h"
#include "tests/test_util.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>

namespace rovio {
namespace {

void ExpectError(const std::function<void()>& action, const std::string& file,
                 const std::string& field, const std::string& problem_part) {
  const InputError e = ThrowsInputError(action);
  EXPECT_EQ(e.file(), file);
  EXPECT_EQ(e.field(), field);
  EXPECT_NE(e.problem().find(problem_part), std::string::npos) << e.what();
  const std::string prefix = field.empty() ? file + ": " : file + ": " + field + ": ";
  EXPECT_EQ(std::string(e.what()).rfind(prefix, 0), 0u) << e.what();
}

TEST(InputErrorTest, FormatsFileFieldProblemOnOneLine) {
  EXPECT_STREQ(InputError("a.json", "b.c", "bad").what(), "a.json: b.c: bad");
  EXPECT_STREQ(InputError("a.json", "", "bad").what(), "a.json: bad");
  EXPECT_STREQ(InputError("", "b", "bad").what(), "b: bad");
  EXPECT_STREQ(InputError("f", "g", "two\nlines\r").what(), "f: g: two lines ");
  EXPECT_EQ(InputError("f", "g", "two\nlines").problem(), "two\nlines");
}

TEST(ParseJsonTest, SyntaxErrorNamesOrigin) {
  const InputError e = ThrowsInputError([] { ParseJsonText("{\"a\": }", "x.json"); });
  EXPECT_EQ(e.file(), "x.json");
  EXPECT_EQ(std::string(e.what()).rfind("x.json: invalid JSON: ", 0), 0u) << e.what();
  // nlohmann's "[json.exception...] " prefix is stripped.
  EXPECT_EQ(std::string(e.what()).find("json.exception"), std::string::npos) << e.what();
}

TEST(ParseJsonTest, NanAndInfinityLiteralsAreSyntaxErrors) {
  // JSON has no NaN/Infinity literals; nlohmann rejects them while parsing.
  for (const char* text : {"{\"fx\": NaN}", "{\"fx\": Infinity}", "{\"fx\": -Infinity}"}) {
    const InputError e = ThrowsInputError([&] { ParseJsonText(text, "p.json"); });
    EXPECT_EQ(std::string(e.what()).rfind("p.json: invalid JSON", 0), 0u) << e.what();
  }
}

TEST(ParseJsonTest, OverflowingNumberIsInputError) {
  // nlohmann throws out_of_range (not parse_error) for 1e999; it must still be bad input.
  for (const char* text : {"{\"fx\": 1e999}", "{\"fx\": -1e999}"}) {
    const InputError e = ThrowsInputError([&] { ParseJsonText(text, "p.json"); });
    EXPECT_EQ(e.file(), "p.json");
    EXPECT_NE(std::string(e.what()).find("overflow"), std::string::npos) << e.what();
  }
}

TEST(ParseJsonTest, UnderflowingNumberReadsAsZero) {
  const Json json = ParseJsonText("{\"x\": 1e-999}", "p.json");
  EXPECT_EQ(JsonFields(json, "p.json").Number("x"), 0.0);
}

TEST(ReadJsonFileTest, MissingFile) {
  const std::string path = "/nonexistent/dir/params.json";
  ExpectError([&] { ReadJsonFile(path); }, path, "", "cannot open file");
}

TEST(ReadJsonFileTest, ReadsFile) {
  const std::filesystem::path path =
      std::filesystem::temp_directory_path() / ("json_fields_test_" + std::to_string(getpid()));
  {
    std::ofstream out(path);
    out << "{\"a\": [1, 2]}";
  }
  const Json json = ReadJsonFile(path.string());
  std::filesystem::remove(path);
  EXPECT_EQ(json, Json::parse("{\"a\": [1, 2]}"));
}

TEST(JsonFieldsTest, TopLevelMustBeObject) {
  const Json json = Json::array();
  ExpectError([&] { JsonFields(json, "f.json"); }, "f.json", "(top level)", "expected an object");
}

TEST(JsonFieldsTest, NumberChecks) {
  const Json json = ParseJsonText(R"({"a": 1.5, "s": "1.5", "n": null, "b": true})", "f");
  const JsonFields f(json, "f", "top");
  EXPECT_EQ(f.Number("a"), 1.5);
  EXPECT_EQ(f.Number("a", 1.5, 1.5), 1.5);  // bounds are inclusive
  ExpectError([&] { f.Number("missing"); }, "f", "top.missing", "missing required field");
  ExpectError([&] { f.Number("s"); }, "f", "top.s", "expected a number, found string");
  ExpectError([&] { f.Number("n"); }, "f", "top.n", "expected a number, found null");
  ExpectError([&] { f.Number("b"); }, "f", "top.b", "expected a number, found boolean");
  ExpectError([&] { f.Number("a", 2.0, 3.0); }, "f", "top.a", "outside [2, 3]");
  ExpectError([&] { f.Number("a", 0.0, 1.0); }, "f", "top.a", "outside [0, 1]");
}

TEST(JsonFieldsTest, NonFiniteNumberBuiltInMemory) {
  Json json;
  json["nan"] = std::numeric_limits<double>::quiet_NaN();
  json["inf"] = std::numeric_limits<double>::infinity();
  const JsonFields f(json, "mem");
  ExpectError([&] { f.Number("nan"); }, "mem", "nan", "must be finite");
  ExpectError([&] { f.Number("inf"); }, "mem", "inf", "must be finite");
}

TEST(JsonFieldsTest, OptionalFallbacks) {
  const Json json = ParseJsonText(R"({"a": 2, "n": null, "t": false, "s": "x"})", "f");
  const JsonFields f(json, "f");
  EXPECT_TRUE(f.Has("a"));
  EXPECT_FALSE(f.Has("n"));  // null counts as absent
  EXPECT_FALSE(f.Has("zz"));
  EXPECT_EQ(f.NumberOr("zz", 7.0), 7.0);
  EXPECT_EQ(f.NumberOr("n", 7.0), 7.0);
  EXPECT_EQ(f.NumberOr("a", 7.0), 2.0);
  ExpectError([&] { f.NumberOr("a", 0.0, 3.0, 4.0); }, "f", "a", "outside");
  EXPECT_EQ(f.IntegerOr("zz", 5), 5);
  EXPECT_EQ(f.IntegerOr("a", 5), 2);
  EXPECT_EQ(f.BoolOr("t", true), false);
  EXPECT_EQ(f.BoolOr("zz", true), true);
  ExpectError([&] { f.BoolOr("a", true); }, "f", "a", "expected true or false");
  EXPECT_EQ(f.StringOr("s", "y"), "x");
  EXPECT_EQ(f.StringOr("zz", "y"), "y");
}

TEST(JsonFieldsTest, IntegerChecks) {
  const Json json = ParseJsonText(
      R"({"i": 3, "neg": -4, "f": 3.0, "big": 4294967297, "huge": 18446744073709551615})", "f");
  const JsonFields f(json, "f");
  EXPECT_EQ(f.Integer("i"), 3);
  EXPECT_EQ(f.Integer("neg"), -4);
  ExpectError([&] { f.Integer("f"); }, "f", "f", "expected an integer, found number");
  ExpectError([&] { f.Integer("i", 4); }, "f", "i", "outside [4, ");
  ExpectError([&] { f.Integer("neg", 0); }, "f", "neg", "value -4 is outside");
  ExpectError([&] { f.Integer("big"); }, "f", "big", "value 4294967297 is outside");
  // 2^64-1 is stored unsigned; it must not wrap to -1 and pass an unbounded check.
  ExpectError([&] { f.Integer("huge"); }, "f", "huge", "value 18446744073709551615 is outside");
}

TEST(JsonFieldsTest, StringsAndChoices) {
  const Json json = ParseJsonText(R"({"s": "scan", "n": 1})", "f");
  const JsonFields f(json, "f", "frames[2]");
  EXPECT_EQ(f.String("s"), "scan");
  ExpectError([&] { f.String("n"); }, "f", "frames[2].n", "expected a string, found number");
  EXPECT_EQ(f.Choice("s", {"scan", "colors"}), "scan");
  ExpectError([&] { f.Choice("s", {"up", "down"}); }, "f", "frames[2].s",
              "unknown value \"scan\" (expected down|up)");
  EXPECT_EQ(f.ChoiceOr("zz", {"a"}, "a"), "a");
}

TEST(JsonFieldsTest, NumberArrays) {
  const Json json =
      ParseJsonText(R"({"d": [0.1, -0.2, 0, 0, 0.01], "bad": [1, "x"], "o": 3})", "f");
  const JsonFields f(json, "f", "camera");
  EXPECT_EQ(f.Numbers("d", 5), (std::vector<double>{0.1, -0.2, 0, 0, 0.01}));
  ExpectError([&] { f.Numbers("d", 4); }, "f", "camera.d", "expected 4 numbers, found 5");
  ExpectError([&] { f.Numbers("d", 5, -0.1, 1.0); }, "f", "camera.d[1]", "outside");
  ExpectError([&] { f.NumberList("d", 1, 3); }, "f", "camera.d", "expected 1 to 3 numbers");
  EXPECT_EQ(f.NumberList("d", 0, 10).size(), 5u);
  ExpectError([&] { f.NumberList("bad", 0, 10); }, "f", "camera.bad[1]", "expected a number");
  ExpectError([&] { f.NumberList("o", 0, 10); }, "f", "camera.o", "expected an array");
}

TEST(JsonFieldsTest, NestedPaths) {
  const Json json =
      ParseJsonText(R"({"heads": {"down": {"pitch_deg": "x"}}, "frames": [{}, {"id": 1}, 3]})", "f");
  const JsonFields top(json, "f");
  const JsonFields down = top.Object("heads").Object("down");
  EXPECT_EQ(down.PathOf("pitch_deg"), "heads.down.pitch_deg");
  ExpectError([&] { down.Number("pitch_deg"); }, "f", "heads.down.pitch_deg", "expected a number");
  ExpectError([&] { top.Object("frames"); }, "f", "frames", "expected an object, found array");
  EXPECT_FALSE(top.OptionalObject("nothing").has_value());
  ExpectError([&] { top.ObjectArray("frames"); }, "f", "frames[2]", "expected an object");
  ExpectError([&] { top.ObjectArray("heads"); }, "f", "heads", "expected an array, found object");
}

TEST(JsonFieldsTest, ObjectArrayElementPaths) {
  const Json json = ParseJsonText(R"({"frames": [{"id": "a"}, {"id": 1}]})", "f");
  const std::vector<JsonFields> frames = JsonFields(json, "f").ObjectArray("frames");
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(frames[0].String("id"), "a");
  ExpectError([&] { frames[1].String("id"); }, "f", "frames[1].id", "expected a string");
}

TEST(JsonFieldsTest, RejectUnknownKeys) {
  const Json json = ParseJsonText(R"({"a": 1, "pitchdeg": 2})", "f");
  const JsonFields f(json, "f", "heads.up");
  ExpectError([&] { f.RejectUnknownKeys({"a", "pitch_deg"}); }, "f", "heads.up.pitchdeg",
              "unknown field");
  EXPECT_NO_THROW(f.RejectUnknownKeys({"a", "pitchdeg"}));
}

}  // namespace
}  // namespace rovio
