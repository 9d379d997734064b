// Fit-structure files: what `aerotune fit` adjusts (docs/model-format.md,
// "Fit structures"). A parametric model file (free or fixed parameters,
// bounds, `stage: time`) with two more keys: `delays`, a pure delay per
// input given by a parameter (e^{-s tau} in the frequency fit, its Padé
// approximant of `pade_order` in the model written out), and `pairs`, the
// input-output pairs to match with their frequency ranges.
#pragma once

#include <limits>
#include <string>
#include <vector>

#include "aerotune/io/model_file.hpp"
#include "aerotune/lti/pade_delay.hpp"

namespace aerotune {

struct FitDelay {
  InputDelay delay;      // input, parameter, Padé order
  std::string location;  // "file:line: delays.INPUT"
};

struct FitPair {
  std::string input, output;
  double from_hz = 0.0;
  double to_hz = std::numeric_limits<double>::infinity();
  std::string location;  // "file:line: pairs[i]"
};

struct FitStructure {
  Model model;  // parametric, continuous; its parameters are the fit's start
  std::vector<FitDelay> delays;
  std::vector<FitPair> pairs;  // at least one

  // Per input, the index of its delay parameter or -1 (FitModel::input_delays).
  std::vector<int> input_delays() const;
};

// Reads and checks a structure; InputError "file:line: key: what" with
// the nearest valid name for an unknown channel, parameter or key.
FitStructure load_fit_structure(const std::string& path);
FitStructure parse_fit_structure(const std::string& text, const std::string& source);

}  // namespace aerotune
