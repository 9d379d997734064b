#include "aerotune/core/suggest.hpp"

#include <algorithm>
#include <cctype>
#include <numeric>

namespace aerotune {

int edit_distance(const std::string& a, const std::string& b) {
  std::vector<int> row(b.size() + 1);
  std::iota(row.begin(), row.end(), 0);
  for (std::size_t i = 1; i <= a.size(); ++i) {
    int diagonal = row[0];
    row[0] = static_cast<int>(i);
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const int substitution = diagonal + (a[i - 1] == b[j - 1] ? 0 : 1);
      diagonal = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, substitution});
    }
  }
  return row[b.size()];
}

namespace {
std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}
}  // namespace

std::string nearest_name(const std::string& name, const std::vector<std::string>& candidates) {
  // A name that differs in case only is meant, however long.
  const std::string blind_name = lower(name);
  for (const auto& candidate : candidates) {
    if (candidate != name && lower(candidate) == blind_name) return candidate;
  }
  const int limit = std::max(2, static_cast<int>(name.size()) / 3);
  std::string best;
  // Rank by edit distance, then by the case-blind distance ("kd" means "kD"
  // more likely than "kP"), then by list order.
  int best_distance = limit + 1, best_blind = 0;
  for (const auto& candidate : candidates) {
    const int d = edit_distance(name, candidate);
    if (d > limit) continue;
    const int blind = edit_distance(blind_name, lower(candidate));
    if (d < best_distance || (d == best_distance && blind < best_blind)) {
      best_distance = d;
      best_blind = blind;
      best = candidate;
    }
  }
  return best;
}

std::string did_you_mean(const std::string& name, const std::vector<std::string>& candidates) {
  const std::string best = nearest_name(name, candidates);
  return best.empty() ? std::string() : " (did you mean '" + best + "'?)";
}

}  // namespace aerotune
