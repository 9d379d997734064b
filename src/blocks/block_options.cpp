#include "aerotune/blocks/block_options.hpp"

#include <fmt/format.h>

#include <cerrno>
#include <cstdlib>
#include <set>

#include "aerotune/core/error.hpp"
#include "aerotune/core/suggest.hpp"

namespace aerotune {

BlockOptions::BlockOptions(std::vector<BlockOption> given, std::string block, std::string type,
                           std::string location)
    : given_(std::move(given)),
      block_(std::move(block)),
      type_(std::move(type)),
      location_(std::move(location)) {}

const BlockOption* BlockOptions::find(const std::string& name) const {
  for (const auto& o : given_) {
    if (o.name == name) return &o;
  }
  return nullptr;
}

bool BlockOptions::has(const std::string& name) const { return find(name) != nullptr; }

void BlockOptions::fail(const std::string& name, const std::string& message) const {
  const BlockOption* o = find(name);
  const std::string& where = o && !o->location.empty() ? o->location : location_;
  throw InputError(fmt::format("{}block '{}' ({}): option '{}' {}", where.empty() ? "" : where + ": ",
                               block_, type_, name, message));
}

void BlockOptions::check(const std::vector<BlockOptionInfo>& known) const {
  std::vector<std::string> names;
  for (const auto& k : known) names.push_back(k.name);
  std::set<std::string> seen;
  for (const auto& o : given_) {
    if (!seen.insert(o.name).second) fail(o.name, "is given twice");
    bool ok = false;
    for (const auto& n : names) ok = ok || n == o.name;
    if (ok) continue;
    if (names.empty()) fail(o.name, "is not known: this block type takes no options");
    fail(o.name, fmt::format("is not known{}; options of {}: {}", did_you_mean(o.name, names),
                             type_, fmt::join(names, ", ")));
  }
}

std::string BlockOptions::choice(const std::string& name, const std::vector<std::string>& choices,
                                 const std::string& fallback) const {
  const BlockOption* o = find(name);
  if (!o) return fallback;
  for (const auto& c : choices) {
    if (c == o->value) return c;
  }
  fail(name, fmt::format("= '{}' is not one of {}{}", o->value, fmt::join(choices, ", "),
                         did_you_mean(o->value, choices)));
}

int BlockOptions::integer(const std::string& name, int lo, int hi, int fallback) const {
  const BlockOption* o = find(name);
  if (!o) return fallback;
  errno = 0;
  char* end = nullptr;
  const long v = std::strtol(o->value.c_str(), &end, 10);
  if (o->value.empty() || *end != '\0' || errno != 0 || v < lo || v > hi) {
    fail(name, fmt::format("= '{}' must be an integer in [{}, {}]", o->value, lo, hi));
  }
  return static_cast<int>(v);
}

}  // namespace aerotune
