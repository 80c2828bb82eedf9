#pragma once
// "did you mean" for misspelt keys and options: the closest of the known names by edit
// distance, if it is close enough to be a plausible typo.
#include <string>
#include <vector>

namespace gd {

std::size_t edit_distance(const std::string& a, const std::string& b);
// The known name nearest to `word` (at most `max_distance` edits; one that starts with `word`
// counts as none), or empty.
std::string closest_name(const std::string& word, const std::vector<std::string>& known,
                         std::size_t max_distance = 2);
// The known names for a message: "a", "b" (every factory's "unknown ... (known: ...)").
std::string quoted_names(const std::vector<std::string>& names);
// " (did you mean 'x'?)" or empty.
std::string did_you_mean(const std::string& word, const std::vector<std::string>& known);

}  // namespace gd
