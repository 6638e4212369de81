// SPDX-License-Identifier: MIT
// tilt::first_invalid_utf8 against the sequences RFC 3629 allows and forbids.
#include <gtest/gtest.h>

#include <string>

#include "tilt/utf8.hpp"

using namespace tilt;

TEST(Utf8, ValidTextPasses)
{
	EXPECT_EQ(first_invalid_utf8(""), std::nullopt);
	EXPECT_EQ(first_invalid_utf8("adxc1501 serial 4711"), std::nullopt);
	EXPECT_EQ(first_invalid_utf8("25 \xc2\xb0" "C, \xc2\xb1" "1 g"), std::nullopt); // ° ±
	EXPECT_EQ(first_invalid_utf8("\xe2\x82\xac"), std::nullopt);                   // €
	EXPECT_EQ(first_invalid_utf8("\xf0\x9f\x9a\x97"), std::nullopt);                // U+1F697
	EXPECT_EQ(first_invalid_utf8("\xf4\x8f\xbf\xbf"), std::nullopt);                // U+10FFFF
	EXPECT_EQ(first_invalid_utf8(std::string("a\0b", 3)), std::nullopt);
}

TEST(Utf8, InvalidSequencesGiveTheirOffset)
{
	EXPECT_EQ(first_invalid_utf8("ab\xff"), 2u);
	EXPECT_EQ(first_invalid_utf8("\x80"), 0u);             // a lone continuation byte
	EXPECT_EQ(first_invalid_utf8("x\xc3"), 1u);            // cut short
	EXPECT_EQ(first_invalid_utf8("\xc0\xaf"), 0u);         // overlong '/'
	EXPECT_EQ(first_invalid_utf8("\xe0\x80\xaf"), 0u);     // overlong, 3 bytes
	EXPECT_EQ(first_invalid_utf8("\xf0\x80\x80\xaf"), 0u); // overlong, 4 bytes
	EXPECT_EQ(first_invalid_utf8("\xed\xa0\x80"), 0u);     // a UTF-16 surrogate
	EXPECT_EQ(first_invalid_utf8("\xf4\x90\x80\x80"), 0u); // above U+10FFFF
	EXPECT_EQ(first_invalid_utf8("\xe2\x82x"), 0u);        // bad third byte
	EXPECT_EQ(first_invalid_utf8("ok \xc2\xb0 then \xfe"), 11u);
	EXPECT_EQ(utf8_problem("ab\xff"), "byte 2 is 0xff");
	EXPECT_EQ(utf8_problem("fine"), "");
}
