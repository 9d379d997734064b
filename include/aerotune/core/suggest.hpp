// "Did you mean" support for unknown names (keys, signals, parameters).
#pragma once

#include <string>
#include <vector>

namespace aerotune {

// Levenshtein edit distance between two strings (case-sensitive).
int edit_distance(const std::string& a, const std::string& b);

// The candidate nearest to `name`, or "" when none is plausibly meant: one
// that differs in case only, else the nearest by edit distance within
// max(2, name.size() / 3) (ties to the smaller case-blind distance, then to
// list order).
std::string nearest_name(const std::string& name, const std::vector<std::string>& candidates);

// " (did you mean 'x'?)" or "" when there is no plausible candidate.
std::string did_you_mean(const std::string& name, const std::vector<std::string>& candidates);

}  // namespace aerotune
