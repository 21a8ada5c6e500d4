// io/text.h, the lines and words the text readers (OBJ, the PLY header and ASCII body, ASCII
// STL) share: where lines end, which characters separate words, and the line numbers errors
// report.
#include <gtest/gtest.h>

#include <string>
#include <string_view>
#include <vector>

#include "io/text.h"

namespace lightcast::io {
namespace {

struct Line {
  std::string text;
  size_t number;
  bool ended;
  bool operator==(const Line&) const = default;
};

std::vector<Line> lines_of(std::string_view text) {
  std::vector<Line> out;
  Lines lines(text);
  std::string_view line;
  while (lines.next(line)) out.push_back({std::string(line), lines.number(), lines.ended()});
  return out;
}

TEST(ModelFilesText, LinesEndAtNewlinesOnlyAndTheLastNeedNotEnd) {
  EXPECT_TRUE(lines_of("").empty());
  EXPECT_EQ(lines_of("a\n"), (std::vector<Line>{{"a", 1, true}}));
  EXPECT_EQ(lines_of("a\r\n\nb c"),
            (std::vector<Line>{{"a\r", 1, true}, {"", 2, true}, {"b c", 3, false}}));
  // A lone '\r' is part of its line.
  EXPECT_EQ(lines_of("a\rb\n"), (std::vector<Line>{{"a\rb", 1, true}}));
}

TEST(ModelFilesText, LinesSayWhereTheNextLineStarts) {
  Lines lines("ply\nend_header\nBIN");
  std::string_view line;
  ASSERT_TRUE(lines.next(line));
  ASSERT_TRUE(lines.next(line));
  EXPECT_EQ(line, "end_header");
  EXPECT_EQ(lines.pos(), 15u);
  EXPECT_EQ(lines.number(), 2u);
}

TEST(ModelFilesText, WordsAreSeparatedByBlanksAndLineBreaksAndCountLines) {
  Words w(" solid\tname\r\n\n  facet  normal\n");
  EXPECT_EQ(w.next(), "solid");
  EXPECT_EQ(w.line(), 1u);
  EXPECT_EQ(w.next(), "name");
  EXPECT_EQ(w.next(), "facet");
  EXPECT_EQ(w.line(), 3u);
  EXPECT_EQ(w.next(), "normal");
  EXPECT_EQ(w.next(), "");  // the end: the last line break counted on the way
  EXPECT_EQ(w.line(), 4u);
  EXPECT_EQ(w.remaining(), 0u);
}

TEST(ModelFilesText, SkipLineStopsAtItsLineBreak) {
  Words w("solid a name with words\nfacet");
  EXPECT_EQ(w.next(), "solid");
  w.skip_line();
  EXPECT_EQ(w.line(), 1u);
  EXPECT_EQ(w.next(), "facet");
  EXPECT_EQ(w.line(), 2u);
}

TEST(ModelFilesText, SkipSpaceStopsAtAWordForInPlaceParsing) {
  Words w("1.5 \n\t-2", 0, 7);
  ASSERT_TRUE(w.skip_space());
  EXPECT_EQ(*w.here(), '1');
  w.advance(3);
  ASSERT_TRUE(w.skip_space());
  EXPECT_EQ(std::string_view(w.here(), size_t(w.end() - w.here())), "-2");
  EXPECT_EQ(w.line(), 8u);
  w.advance(2);
  EXPECT_FALSE(w.skip_space());
}

TEST(ModelFilesText, AWordStartsWhereTheCursorIs) {
  Words w("end_header\nrest", 11, 2);
  EXPECT_EQ(w.next(), "rest");
  EXPECT_EQ(w.line(), 2u);
  EXPECT_FALSE(is_blank('\n'));
  EXPECT_TRUE(is_space('\n'));
  EXPECT_TRUE(is_blank('\r'));
}

}  // namespace
}  // namespace lightcast::io
