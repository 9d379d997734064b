// A seeded mutation harness for the file parsers: each round mutates a
// shipped file (byte flips, insertions, deletions, repeated or dropped lines,
// numbers replaced by extreme values, invalid UTF-8, truncation) and hands
// it to a parser, which must either accept it or throw an InputError that
// names the file: never another exception, never a crash (the suite runs
// under AddressSanitizer too). The same seed gives the same mutations, so a
// failure is reproduced by its round number.
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "aerotune/core/error.hpp"

namespace aerotune::testing {

class Mutator {
 public:
  explicit Mutator(std::uint64_t seed) : rng_(seed) {}

  std::string mutate(const std::string& text) {
    std::string s = text;
    const int edits = 1 + pick(3);
    for (int e = 0; e < edits && !s.empty(); ++e) s = one(s);
    return s;
  }

 private:
  int pick(int n) { return static_cast<int>(rng_() % static_cast<std::uint64_t>(n)); }
  std::size_t at(const std::string& s) { return rng_() % (s.size() + 1); }

  std::string one(const std::string& s) {
    static const std::vector<std::string> kValues = {
        "1e308",  "-1e308", "1.8e19", "99999999999999999999999", "nan",  ".nan", "inf", "-.inf",
        "0",      "-0",     "1e-320", "\"1.3\"",                 "!!str 1.3", "~",  "[]",  "{}",
        "\xff\xfe", "\xc3\x28", "'",    "\"",     ":",           "- ",       "#",   "\t"};
    std::string out = s;
    switch (pick(9)) {
      case 0: {  // flip a byte
        const std::size_t i = rng_() % s.size();
        out[i] = static_cast<char>(out[i] ^ (1 << pick(8)));
        break;
      }
      case 1:  // insert a random byte
        out.insert(at(s), 1, static_cast<char>(pick(256)));
        break;
      case 2: {  // delete a run
        const std::size_t i = rng_() % s.size();
        out.erase(i, 1 + pick(8));
        break;
      }
      case 3: {  // a number replaced by an extreme value
        std::size_t i = s.find_first_of("0123456789", rng_() % s.size());
        if (i == std::string::npos) i = s.find_first_of("0123456789");
        if (i == std::string::npos) break;
        std::size_t j = i;
        while (j < s.size() && (std::isdigit(static_cast<unsigned char>(s[j])) || s[j] == '.' ||
                                s[j] == 'e' || s[j] == '-' || s[j] == '+')) {
          ++j;
        }
        out.replace(i, j - i, kValues[pick(static_cast<int>(kValues.size()))]);
        break;
      }
      case 4: {  // a line repeated
        const std::size_t b = s.rfind('\n', rng_() % s.size());
        const std::size_t start = b == std::string::npos ? 0 : b + 1;
        const std::size_t end = s.find('\n', start);
        const std::string line = s.substr(start, end == std::string::npos ? std::string::npos
                                                                           : end - start + 1);
        out.insert(start, line);
        break;
      }
      case 5: {  // a line dropped
        const std::size_t b = s.rfind('\n', rng_() % s.size());
        const std::size_t start = b == std::string::npos ? 0 : b + 1;
        const std::size_t end = s.find('\n', start);
        out.erase(start, end == std::string::npos ? std::string::npos : end - start + 1);
        break;
      }
      case 6:  // a token inserted
        out.insert(at(s), kValues[pick(static_cast<int>(kValues.size()))]);
        break;
      case 7:  // truncated
        out.resize(rng_() % s.size());
        break;
      default: {  // two bytes swapped
        const std::size_t i = rng_() % s.size(), j = rng_() % s.size();
        std::swap(out[i], out[j]);
        break;
      }
    }
    return out;
  }

  std::mt19937_64 rng_;
};

// `rounds` mutations of `seed_text`, each parsed by `parse` (given the text):
// accepted, or an InputError whose message starts with `source` (or, for a
// file the source refers to, names it as "referenced at <source>"). Returns the
// number of rounds accepted (a harness that accepts nothing, or rejects
// nothing, mutates badly: the callers check both counts).
inline int fuzz_parser(const std::string& seed_text, const std::string& source, int rounds,
                       std::uint64_t seed, const std::function<void(const std::string&)>& parse,
                       int* rejected = nullptr) {
  Mutator mutator(seed);
  int accepted = 0, refused = 0;
  for (int round = 0; round < rounds; ++round) {
    const std::string text = mutator.mutate(seed_text);
    try {
      parse(text);
      ++accepted;
    } catch (const InputError& e) {
      ++refused;
      const std::string message = e.what();
      EXPECT_TRUE(message.rfind(source, 0) == 0 ||
                  message.find("referenced at " + source) != std::string::npos)
          << "round " << round << ": an error without the file's name: " << message;
    } catch (const std::exception& e) {
      ADD_FAILURE() << "round " << round << ": not an input error: " << e.what() << "\n--- input:\n"
                    << text;
    }
  }
  if (rejected != nullptr) *rejected = refused;
  return accepted;
}

}  // namespace aerotune::testing
