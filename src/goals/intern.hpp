// A name's index in a union of names, the name appended when absent: how
// the goal context's frequency and time-domain unions grow.
#pragma once

#include <algorithm>
#include <string>
#include <vector>

namespace aerotune::goals_detail {

// Sets `added` when `name` was appended.
inline int intern(std::vector<std::string>& list, const std::string& name, bool& added) {
  const auto it = std::find(list.begin(), list.end(), name);
  if (it != list.end()) return static_cast<int>(it - list.begin());
  list.push_back(name);
  added = true;
  return static_cast<int>(list.size()) - 1;
}

}  // namespace aerotune::goals_detail
