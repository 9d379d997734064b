#include "cli/frequency_grid.hpp"

#include <fmt/format.h>

#include <charconv>
#include <cmath>

#include "aerotune/core/error.hpp"
#include "aerotune/lti/frequency_response.hpp"

namespace aerotune::cli {

namespace {

constexpr long long kMaxPoints = 1000000;

std::vector<std::string> split(const std::string& text, char separator) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (true) {
    const std::size_t end = text.find(separator, start);
    parts.push_back(text.substr(start, end == std::string::npos ? std::string::npos : end - start));
    if (end == std::string::npos) return parts;
    start = end + 1;
  }
}

std::string trim(const std::string& s) {
  const auto first = s.find_first_not_of(" \t");
  if (first == std::string::npos) return {};
  const auto last = s.find_last_not_of(" \t");
  return s.substr(first, last - first + 1);
}

double parse_hz(const std::string& raw, const std::string& flag, const std::string& whole) {
  const std::string text = trim(raw);
  double value = 0.0;
  const char* first = text.data() + (!text.empty() && text[0] == '+' ? 1 : 0);
  const char* last = text.data() + text.size();
  const auto result = std::from_chars(first, last, value);
  if (text.empty() || result.ec != std::errc() || result.ptr != last) {
    throw InputError(fmt::format("{}: '{}' in '{}' is not a number (expected F, F1,F2,... or "
                                 "F0:F1:N for N log-spaced points)",
                                 flag, text, whole));
  }
  if (!std::isfinite(value) || value <= 0.0) {
    throw InputError(fmt::format("{}: frequency {} Hz in '{}' must be finite and > 0", flag, text,
                                 whole));
  }
  return value;
}

}  // namespace

std::vector<double> parse_frequency_grid(const std::string& text, const std::string& flag) {
  if (trim(text).empty()) {
    throw InputError(fmt::format("{}: empty frequency list (expected F, F1,F2,... or F0:F1:N)", flag));
  }
  if (text.find(':') != std::string::npos) {
    const auto parts = split(text, ':');
    if (parts.size() != 3 || text.find(',') != std::string::npos) {
      throw InputError(fmt::format(
          "{}: '{}' is not a range; expected F0:F1:N (N log-spaced points from F0 to F1 Hz)", flag,
          text));
    }
    const double f0 = parse_hz(parts[0], flag, text);
    const double f1 = parse_hz(parts[1], flag, text);
    const std::string count_text = trim(parts[2]);
    long long count = 0;
    const auto result =
        std::from_chars(count_text.data(), count_text.data() + count_text.size(), count);
    if (count_text.empty() || result.ec != std::errc() ||
        result.ptr != count_text.data() + count_text.size() || count < 1 || count > kMaxPoints) {
      throw InputError(fmt::format("{}: point count '{}' in '{}' must be an integer from 1 to {}",
                                   flag, count_text, text, kMaxPoints));
    }
    if (count == 1 && f0 != f1) {
      throw InputError(fmt::format("{}: '{}' asks for 1 point between two different frequencies; "
                                   "give one frequency instead",
                                   flag, text));
    }
    return logspace(f0, f1, static_cast<int>(count));
  }
  std::vector<double> out;
  for (const auto& part : split(text, ',')) out.push_back(parse_hz(part, flag, text));
  return out;
}

}  // namespace aerotune::cli
