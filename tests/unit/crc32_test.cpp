// SPDX-License-Identifier: MIT
#include <string>

#include <gtest/gtest.h>

#include "tilt/crc32.hpp"

// The CRC-32 (IEEE 802.3, zlib) check value of "123456789" is 0xcbf43926, the
// catalogue's reference for this polynomial; the empty input's CRC is 0.
TEST(Crc32, MatchesTheCatalogueCheckValue)
{
	EXPECT_EQ(tilt::crc32_hex("123456789"), "cbf43926");
	EXPECT_EQ(tilt::crc32_hex(""), "00000000");
}

TEST(Crc32, IsEightLowerCaseHexDigitsWithLeadingZeros)
{
	// "a" is 0xe8b7be43; a value below 0x10000000 keeps its leading zero.
	EXPECT_EQ(tilt::crc32_hex("a"), "e8b7be43");
	const std::string h = tilt::crc32_hex("tilt");
	ASSERT_EQ(h.size(), 8U);
	for (const char c : h)
		EXPECT_TRUE((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f')) << h;
}

TEST(Crc32, CoversBytesAfterANul)
{
	const std::string with_nul("ab\0c", 4);
	EXPECT_NE(tilt::crc32_hex(with_nul), tilt::crc32_hex("ab"));
}
