// SPDX-License-Identifier: MIT
#include "prompt.hpp"

#include <cctype>
#include <cstdio>
#include <iostream>

namespace tiltctl {
namespace {

std::string read_answer()
{
	std::string line;
	if (!std::getline(std::cin, line))
		throw prompt_cancelled("no answer (end of input); use --yes in scripts");
	return line;
}

} // namespace

void wait_for_enter(const std::string &instruction, bool yes)
{
	if (yes) {
		std::fprintf(stderr, "%s.\n", instruction.c_str());
		return;
	}
	std::fprintf(stderr, "%s, then press Enter ", instruction.c_str());
	std::fflush(stderr);
	read_answer();
}

bool confirm(const std::string &question, bool yes)
{
	if (yes) {
		std::fprintf(stderr, "%s yes (--yes)\n", question.c_str());
		return true;
	}
	std::fprintf(stderr, "%s [y/N] ", question.c_str());
	std::fflush(stderr);
	std::string a = read_answer();
	for (auto &c : a)
		c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
	return a == "y" || a == "yes";
}

} // namespace tiltctl
