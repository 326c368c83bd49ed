#pragma once
/// Small string helpers shared by the config loader, URI parser and CLI.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace parallax::text {

std::vector<std::string> split(std::string_view s, char sep);
std::string trim(std::string_view s);
bool startsWith(std::string_view s, std::string_view prefix);
/// Levenshtein edit distance, for "did you mean" suggestions.
std::size_t editDistance(std::string_view a, std::string_view b);
/// "Natural" order: "frame2" < "frame10".
bool naturalLess(const std::string& a, const std::string& b);
/// Shortest decimal text that reads back to exactly the same double.
std::string formatDouble(double v);
/// A whole decimal number and nothing else ("12"; not "12abc", " 12", "" or one beyond int).
bool parseInt(std::string_view s, int& out);
/// "WIDTHxHEIGHT" of two whole numbers and nothing else ("640x480"; not "640x480x3" or "640x").
bool parseSize(std::string_view s, int& width, int& height);
/// A frame's index as the six-digit stem of its files ("000042"): clips, recordings and per-frame outputs.
std::string frameStem(std::int64_t index);

}  // namespace parallax::text
