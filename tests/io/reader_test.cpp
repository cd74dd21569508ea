#include "motionkit/io/reader.hpp"

#include <gtest/gtest.h>

#include "motionkit/core/error.hpp"
#include "support/test_support.hpp"

namespace motionkit {
namespace {

using test::TempDir;

TEST(Reader, FormatFromContentBeforeExtension) {
  TempDir dir;
  EXPECT_EQ(detect_format(dir.write("a.csv", "t,x\n")), InputFormat::csv);
  EXPECT_EQ(detect_format(dir.write("a.tsv", "t\tx\n")), InputFormat::csv);
  EXPECT_EQ(detect_format(dir.write("odd.dat", "PathFileType\t4\n")), InputFormat::trc);
  EXPECT_EQ(detect_format(dir.write("x.mat", "MATLAB 5.0 MAT-file")), InputFormat::mat);
  EXPECT_EQ(detect_format(dir.write("walk.C3D", std::string(512, '\0'))), InputFormat::c3d);
  try {
    detect_format(dir.write("notes.docx", "hello"));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("notes.docx: unknown format"), std::string::npos);
  }
}

TEST(Reader, DirectoriesExpandToKnownFormatsSorted) {
  TempDir dir;
  std::filesystem::create_directory(dir / "data");
  dir.write("data/b.csv", "t,x\n0,1\n");
  dir.write("data/a.csv", "t,x\n0,1\n");
  dir.write("data/README.md", "# notes\n");
  const auto files = expand_inputs({(dir / "data").string()});
  ASSERT_EQ(files.size(), 2u);
  EXPECT_EQ(files[0].filename(), "a.csv");
  EXPECT_EQ(files[1].filename(), "b.csv");
  EXPECT_THROW(expand_inputs({(dir / "nothing").string()}), InputError);
}

TEST(Reader, OptionsValidateAndNameTheField) {
  ReadOptions o;
  o.time_unit = "h";
  EXPECT_THROW(o.validate(), OptionError);
  o = {};
  o.to_unit = "px";
  try {
    o.validate();
    FAIL();
  } catch (const OptionError& e) {
    EXPECT_NE(std::string(e.what()).find("to-unit = 'px': must be m, cm or mm"), std::string::npos);
  }
  o = {};
  o.columns = {{"w", "foo"}};
  EXPECT_THROW(o.validate(), OptionError);
  o = {};
  o.subject = "";
  EXPECT_THROW(o.validate(), OptionError);
}

TEST(Reader, ColumnMapParsing) {
  const auto map = parse_column_map("t=globalTime,x=indexXraw, y = indexYraw");
  EXPECT_EQ(map.at("t"), "globalTime");
  EXPECT_EQ(map.at("y"), "indexYraw");
  EXPECT_THROW(parse_column_map("t"), OptionError);
  EXPECT_THROW(parse_column_map("t=a,t=b"), OptionError);
  EXPECT_THROW(parse_column_map("=a"), OptionError);
  EXPECT_THROW(parse_column_map("t="), OptionError);
  EXPECT_EQ(parse_column_map(",, t=a ,").at("t"), "a");
}

TEST(Reader, ColumnMapQuotedNamesKeepCommasAndQuotes) {
  const auto map = parse_column_map(R"~(t=time, x="hand, x (mm)" ,y=" a=b ",z="say ""z""")~");
  EXPECT_EQ(map.at("t"), "time");
  EXPECT_EQ(map.at("x"), "hand, x (mm)");
  EXPECT_EQ(map.at("y"), " a=b ");
  EXPECT_EQ(map.at("z"), "say \"z\"");
  EXPECT_EQ(map.size(), 4u);
  auto message = [](const std::string& text) {
    try {
      parse_column_map(text);
    } catch (const OptionError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(message(R"(x="hand, x)"), "columns: x=\"hand, x: the quoted name has no closing \"");
  EXPECT_EQ(message(R"(x="a"b,y=c)"), "columns: x=\"a\": text after the closing quote (expected ',' or the end)");
  EXPECT_EQ(message("t=a,x"), "columns: 'x' is not ROLE=NAME (e.g. t=globalTime)");
}

}  // namespace
}  // namespace motionkit
