#pragma once
// "Did you mean": the nearest of a few known words to a mistyped one (config keys and sections,
// subcommands, flags), by edit distance.

#include <string>
#include <vector>

namespace pursuit::tools {

/// The candidate nearest to `word` if it is close enough to be a typo (at most 2 edits, and at most
/// a third of the word's length), else "".
std::string nearest_word(const std::string& word, const std::vector<std::string>& candidates);

/// " (did you mean X?)" for nearest_word, or "".
std::string did_you_mean(const std::string& word, const std::vector<std::string>& candidates);

}  // namespace pursuit::tools
