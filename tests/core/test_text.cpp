// Message text: quoting of user values (runtime/core/src/text.cpp).
#include "confgate/core/text.hpp"

#include <gtest/gtest.h>

#include <string>

namespace {
using confgate::core::printable;
using confgate::core::quote_field;

TEST(QuoteField, ShortValuesAreQuotedOrBare) {
  EXPECT_EQ(quote_field("abc"), "'abc'");
  EXPECT_EQ(quote_field("1.5", 40, false), "1.5");
  EXPECT_EQ(quote_field(""), "''");
}

TEST(QuoteField, LongValuesAreCutWithTheirLength) {
  EXPECT_EQ(quote_field("abcdef", 3), "'abc...' (6 bytes)");
  EXPECT_EQ(quote_field("abcdef", 3, false), "'abc...' (6 bytes)");  // a cut value is always quoted
  EXPECT_EQ(quote_field("abc", 3), "'abc'");
}

// An escape sequence in a CSV field or a YAML scalar must not reach the
// terminal raw: ESC [2J would clear it, a newline would forge a log line.
TEST(QuoteField, ControlBytesAreShownAsHex) {
  EXPECT_EQ(quote_field("a\x1b[2Jb"), "'a\\x1b[2Jb'");
  EXPECT_EQ(quote_field("1\n2\r\t"), "'1\\x0a2\\x0d\\x09'");
  EXPECT_EQ(quote_field(std::string("x\0y", 3)), "'x\\x00y'");
  EXPECT_EQ(quote_field("\x7f"), "'\\x7f'");
  // C1 controls in UTF-8 (U+0080..U+009F: C2 80..C2 9F, CSI is C2 9B).
  EXPECT_EQ(quote_field("\xc2\x9b"
                        "2J"),
            "'\\xc2\\x9b2J'");
  // Other UTF-8 stays readable: U+00E9 (C3 A9), U+00A0 (C2 A0), U+00B0 (C2 B0).
  EXPECT_EQ(quote_field("caf\xc3\xa9 \xc2\xa0 90\xc2\xb0"), "'caf\xc3\xa9 \xc2\xa0 90\xc2\xb0'");
  // The cut counts input bytes; the escapes come after it.
  EXPECT_EQ(quote_field("\x1b\x1b\x1b\x1b", 2), "'\\x1b\\x1b...' (4 bytes)");
  EXPECT_EQ(quote_field("\x1b", 40, false), "\\x1b");
}

TEST(Printable, EscapesControlBytesOnlyAndKeepsLength) {
  EXPECT_EQ(printable("in.csv:3: column 'cy'"), "in.csv:3: column 'cy'");
  EXPECT_EQ(printable("a\nb\x1b"), "a\\x0ab\\x1b");
  EXPECT_EQ(printable(std::string(300, 'x')).size(), 300u);  // no cut: a message stays whole
  EXPECT_EQ(printable("\xc2\x85"), "\\xc2\\x85");            // NEL, a C1 line break
}

// Bytes that are no well-formed UTF-8: a raw 0x9b is CSI to a terminal in
// 8-bit mode, so it and every other stray byte >= 0x80 is escaped, while
// well-formed multi-byte characters (2, 3 and 4 bytes) pass whole.
TEST(Printable, StrayHighBytesAreEscapedWellFormedUtf8Passes) {
  EXPECT_EQ(printable("\x9b"
                      "2J"),
            "\\x9b2J");
  EXPECT_EQ(printable("a\x80\xbf\xff\xfe"), "a\\x80\\xbf\\xff\\xfe");
  EXPECT_EQ(printable("\xc3"), "\\xc3");           // a lead byte at the end
  EXPECT_EQ(printable("\xe2\x82"), "\\xe2\\x82");  // a 3-byte character cut short
  EXPECT_EQ(printable("\xe2\x82\xac \xf0\x9f\x9a\x97"), "\xe2\x82\xac \xf0\x9f\x9a\x97");  // euro sign, a car
  EXPECT_EQ(printable("\xc0\xaf"), "\\xc0\\xaf");  // an overlong '/': C0 is never a lead byte
}

}  // namespace
