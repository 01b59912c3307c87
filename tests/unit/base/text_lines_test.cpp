#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <gtest/gtest.h>

#include "base/text_lines.h"

namespace vergence {
namespace {

using Words = std::vector<std::string_view>;

TEST(TextLines, SplitsLinesAndMarksAnUnterminatedLast) {
    const auto lines = split_lines("a b\r\n\nlast");
    ASSERT_EQ(lines.size(), 3u);
    EXPECT_EQ(lines[0].number, 1);
    EXPECT_EQ(lines[0].text, "a b");  // the CR of a CRLF ending is not part of the line
    EXPECT_FALSE(lines[0].unterminated);
    EXPECT_EQ(lines[1].text, "");
    EXPECT_EQ(lines[2].number, 3);
    EXPECT_EQ(lines[2].text, "last");
    EXPECT_TRUE(lines[2].unterminated);
    EXPECT_TRUE(split_lines("").empty());
    EXPECT_EQ(split_lines("x\n").size(), 1u);  // a final newline ends a line, it starts none
}

TEST(TextLines, WhereIsFileColonLine) { EXPECT_EQ(where("pad.hid", 12), "pad.hid:12: "); }

TEST(TextLines, SplitsWordsOnRunsOfSeparators) {
    EXPECT_EQ(split_words("  E: 0.5\t\t3  "), (Words{"E:", "0.5", "3"}));
    EXPECT_EQ(split_words(""), Words{});
    EXPECT_EQ(split_words(" \t "), Words{});
    EXPECT_EQ(split_words("one"), Words{"one"});
    // Only the separators asked for: a comma is part of a word unless named.
    EXPECT_EQ(split_words("1,2 3"), (Words{"1,2", "3"}));
    EXPECT_EQ(split_words("1,2, 3", kSpaceTabComma), (Words{"1", "2", "3"}));
    EXPECT_EQ(split_words("a\tb c", " "), (Words{"a\tb", "c"}));
}

TEST(TextLines, ParsesFiniteNumbersWhole) {
    double v = 0;
    EXPECT_TRUE(parse_number("-2.5e-3", v));
    EXPECT_EQ(v, -0.0025);
    EXPECT_TRUE(parse_number("7", v));
    EXPECT_EQ(v, 7.0);
    for (std::string_view bad : {"", "+1", " 1", "1 ", "1x", "inf", "nan", "1e999", "."})
        EXPECT_FALSE(parse_number(bad, v)) << "'" << bad << "'";
}

TEST(TextLines, ParsesWholeNumbersOfDigitsOnlyInRange) {
    int i = 0;
    EXPECT_TRUE(parse_whole("2147483647", i));
    EXPECT_EQ(i, 2147483647);
    EXPECT_FALSE(parse_whole("2147483648", i));  // one past INT_MAX
    EXPECT_FALSE(parse_whole("-1", i));  // a sign is not a digit, even for a signed type
    EXPECT_FALSE(parse_whole("+1", i));
    EXPECT_FALSE(parse_whole("", i));
    EXPECT_FALSE(parse_whole("1.0", i));
    std::uint16_t u = 0;
    EXPECT_TRUE(parse_whole("0065535", u));  // leading zeros are digits too
    EXPECT_EQ(u, 65535);
    EXPECT_FALSE(parse_whole("65536", u));
    std::uint64_t big = 0;
    EXPECT_TRUE(parse_whole("18446744073709551615", big));
    EXPECT_EQ(big, ~std::uint64_t{0});
}

}  // namespace
}  // namespace vergence
