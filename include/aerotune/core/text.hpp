// Numbers and lists as text for people (reports, messages, comments in
// generated code), in one spelling everywhere.
#pragma once

#include <string>
#include <vector>

namespace aerotune {

// `digits` significant digits; "inf", "-inf" and "nan" spelled out.
std::string short_number(double value, int digits = 6);

// The items joined by `separator`.
std::string join(const std::vector<std::string>& items, const std::string& separator = ", ");

}  // namespace aerotune
