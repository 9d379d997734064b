// Numbers and lists as text for people (reports, messages, comments in
// generated code), in one spelling everywhere.
#pragma once

#include <string>
#include <vector>

namespace aerotune {

// `digits` significant digits; "inf", "-inf" and "nan" spelled out.
std::string short_number(double value, int digits = 6);

// Whether `text` is well-formed UTF-8 (no overlong forms, no surrogates,
// nothing above U+10FFFF): names read from files end up in JSON and C
// identifiers, which need it.
bool is_valid_utf8(const std::string& text);

// The items joined by `separator`.
std::string join(const std::vector<std::string>& items, const std::string& separator = ", ");

}  // namespace aerotune
