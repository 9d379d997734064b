// Frequency responses from flight records (docs/identification.md, sec. 2):
// per record detrended, Welch spectra for several window lengths on a
// log-spaced grid, the inputs checked for correlation, the responses
// conditioned (SISO, MIMO, or the joint input-output method when the
// injected excitations are given), then the windows combined (composite).
#pragma once

#include <Eigen/Dense>
#include <complex>
#include <string>
#include <vector>

namespace aerotune {

struct FrfOptions {
  // The grid: `points` log-spaced frequencies from from_hz to to_hz (Hz),
  // 0 < from_hz < to_hz < Nyquist, points >= 2.
  double from_hz = 0.1;
  double to_hz = 10.0;
  int points = 100;
  // Composite windows (>= 1), log-spaced in length from the shortest to the
  // longest.
  int windows = 5;
  // Longest window (s). 0: min(longest record / 2, 10 / from_hz); it must
  // hold min_cycles periods of from_hz and fit in the longest record.
  double longest_window_s = 0.0;
  // Shortest window (s). 0: longest / 8, but at least resolution_cycles periods of
  // to_hz and 8 samples.
  double shortest_window_s = 0.0;
  // Fraction of a window shared with the next segment, in [0, 0.9].
  double overlap = 0.5;
  // A window of length T_w is used at frequencies where it holds at least
  // resolution_cycles periods (Hann: its main lobe is +-2 / T_w wide, so 8
  // periods resolve +-25 % of f), and the longest window also down to
  // min_cycles periods, where no window resolves better (>= 1 each).
  double min_cycles = 2.0;
  double resolution_cycles = 8.0;
  // Input checks before Guu is inverted (the source's guideline): a pair of
  // inputs is correlated when its coherence, averaged over the grid and
  // windows, is >= max_input_coherence; a correlated input whose averaged
  // autospectrum is at least secondary_db below the other's is dropped
  // (the other's responses are then SISO), else the pair is reported
  // ill-conditioned and solved as MIMO all the same.
  double max_input_coherence = 0.5;
  double secondary_db = 20.0;
  // Coherence above which a frequency counts as well identified in the
  // summaries (coherent_from_hz, coherent_to_hz).
  double coherence_threshold = 0.6;
  // Subtract each record's straight line from every column first.
  bool detrend = true;

  // Throws InputError naming the first bad field.
  void validate(double sample_time) const;
  // The shortest record that identifies from_hz (s): two windows of
  // min_cycles periods each when the windows are chosen, one when
  // longest_window_s is given.
  double minimum_record_s() const;
};

// The records: columns inputs, then outputs, then instruments (the injected
// excitations, empty for the direct method), in the order of the names.
struct FrfData {
  double sample_time = 0.0;  // s, the same for every record
  std::vector<std::string> inputs, outputs, instruments;
  std::vector<Eigen::MatrixXd> records;  // samples x (inputs + outputs + instruments)
};

enum class FrfMethod {
  kSiso,           // H = Gxy / Gxx: the only input (or the others dropped)
  kMimo,           // H = Guu^-1 Guy over the inputs kept
  kJio,            // joint input-output, from the instruments
  kNotIdentified,  // the input was dropped by the correlation check
};
const char* to_string(FrfMethod method);  // "siso", "mimo", "jio", "not identified"

struct FrfWindowSummary {
  double seconds = 0.0;
  int samples = 0;
  int hop = 0;
  int segments = 0;                 // over every record
  double effective_averages = 0.0;  // n_d (welch_spectra.hpp)
  double from_hz = 0.0;             // lowest frequency it is used at
};

// The correlation check of one pair of channels (inputs, or instruments
// for the joint input-output method).
struct ChannelCorrelation {
  enum class Case { kUncorrelated, kSecondaryDropped, kIllConditioned };
  std::string set;        // "inputs" or "instruments"
  std::string primary;    // the stronger of the two
  std::string secondary;  // the weaker
  double mean_coherence = 0.0;
  double secondary_db = 0.0;  // mean 10 log10(G_ss / G_pp) (<= 0)
  Case result = Case::kUncorrelated;
};
const char* to_string(ChannelCorrelation::Case c);  // "uncorrelated", "secondary dropped", ...

struct FrfPair {
  std::string input, output;
  FrfMethod method = FrfMethod::kSiso;
  std::string note;  // why, when not plainly SISO/MIMO/JIO
  std::vector<std::complex<double>> h;  // one per grid frequency (NaN where none)
  std::vector<double> coherence;        // the composite coherence (see methods)
  std::vector<double> random_error;     // the composite normalised random error
  // Lowest and highest grid frequency with coherence above the threshold
  // (NaN when none), and how many grid points have it.
  double coherent_from_hz = 0.0;
  double coherent_to_hz = 0.0;
  int coherent_points = 0;
};

struct FrfResult {
  std::vector<double> frequencies_hz;
  std::vector<FrfWindowSummary> windows;
  std::vector<ChannelCorrelation> correlations;
  std::vector<FrfPair> pairs;  // input-major: pairs[i * outputs + j]
  std::vector<std::string> notes;
};

// Throws InputError for bad options or data (sizes, too few instruments,
// records too short for from_hz).
FrfResult estimate_frequency_responses(const FrfData& data, const FrfOptions& options);

// arg h in degrees, unwrapped along the grid (continuous from the first
// finite point, which lies in (-180, 180]); NaN where h is not finite.
std::vector<double> unwrapped_phase_deg(const std::vector<std::complex<double>>& h);

}  // namespace aerotune
