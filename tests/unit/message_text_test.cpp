// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <string>

#include "tilt/message_text.hpp"

using namespace tilt;

TEST(MessageText, PlainTextIsQuotedAsIs)
{
	EXPECT_EQ(quoted_text("abc"), "'abc'");
	EXPECT_EQ(quoted_text(""), "''");
	EXPECT_EQ(quoted_text("25 °C"), "'25 °C'"); // valid UTF-8 passes
}

TEST(MessageText, ControlBytesQuotesAndInvalidUtf8AreEscaped)
{
	EXPECT_EQ(quoted_text(std::string("a\nb\tc\rd", 7)), "'a\\nb\\tc\\rd'");
	EXPECT_EQ(quoted_text(std::string("\x1b[2J\0x", 6)), "'\\x1b[2J\\x00x'");
	EXPECT_EQ(quoted_text("it's a \\"), "'it\\'s a \\\\'");
	EXPECT_EQ(quoted_text("\x7f"), "'\\x7f'");
	// A lone continuation byte, a truncated sequence, an overlong '/', a surrogate.
	EXPECT_EQ(quoted_text("\x80"), "'\\x80'");
	EXPECT_EQ(quoted_text("x\xc3"), "'x\\xc3'");
	EXPECT_EQ(quoted_text("\xc0\xaf"), "'\\xc0\\xaf'");
	EXPECT_EQ(quoted_text("\xed\xa0\x80"), "'\\xed\\xa0\\x80'");
}

TEST(MessageText, LongTextIsCutAndItsLengthSaid)
{
	const std::string mb(1 << 20, 'A');
	const std::string q = quoted_text(mb);
	EXPECT_EQ(q, "'" + std::string(quoted_max_bytes, 'A') + "…' (1048576 bytes)");
	// Never inside a multi-byte character.
	std::string deg;
	for (int i = 0; i < 40; ++i)
		deg += "°"; // 2 bytes each
	EXPECT_EQ(quoted_text(deg, 5), "'°°…' (80 bytes)");
	EXPECT_EQ(escaped_text(mb, 3), "AAA…");
	EXPECT_EQ(escaped_text("a\nb"), "a\\nb");
}
