#include "aerotune/ident/frequency_response_estimate.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

#include "aerotune/core/constants.hpp"
#include "aerotune/core/error.hpp"
#include "aerotune/core/text.hpp"
#include "aerotune/ident/composite_window.hpp"
#include "aerotune/ident/joint_input_output.hpp"
#include "aerotune/ident/mimo_conditioning.hpp"
#include "aerotune/ident/welch_spectra.hpp"
#include "aerotune/lti/frequency_response.hpp"

namespace aerotune {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::vector<int> range(int first, int count) {
  std::vector<int> v;
  for (int i = 0; i < count; ++i) v.push_back(first + i);
  return v;
}

// The composite windows' lengths in samples (distinct, longest first).
std::vector<int> window_lengths(const FrfOptions& o, double ts, double longest_record_s) {
  double longest = o.longest_window_s > 0.0 ? o.longest_window_s
                                            : std::min(0.5 * longest_record_s, 10.0 / o.from_hz);
  const double needed = o.min_cycles / o.from_hz;
  if (longest > longest_record_s * (1.0 + 1e-12)) {
    throw InputError(fmt::format("longest window: {} s is longer than the longest record ({} s)",
                                 short_number(longest), short_number(longest_record_s)));
  }
  if (longest < needed * (1.0 - 1e-12)) {
    throw InputError(fmt::format(
        "the longest window ({} s) holds fewer than {} periods of from-hz ({} Hz needs {} s); "
        "give longer records or a higher from-hz",
        short_number(longest), short_number(o.min_cycles), short_number(o.from_hz),
        short_number(needed)));
  }
  double shortest = o.shortest_window_s > 0.0
                        ? o.shortest_window_s
                        : std::max({longest / 8.0, o.resolution_cycles / o.to_hz, 8.0 * ts});
  shortest = std::min(shortest, longest);
  std::vector<int> lengths;
  for (int w = 0; w < o.windows; ++w) {
    const double x = o.windows == 1 ? 0.0 : static_cast<double>(w) / (o.windows - 1);
    const double t = longest * std::pow(shortest / longest, x);
    const int samples = std::max(8, static_cast<int>(std::lround(t / ts)));
    if (std::find(lengths.begin(), lengths.end(), samples) == lengths.end())
      lengths.push_back(samples);
  }
  return lengths;
}

std::string pair_list(const std::vector<std::string>& names) { return join(names, ", "); }

}  // namespace

const char* to_string(FrfMethod method) {
  switch (method) {
    case FrfMethod::kSiso: return "siso";
    case FrfMethod::kMimo: return "mimo";
    case FrfMethod::kJio: return "jio";
    case FrfMethod::kNotIdentified: return "not identified";
  }
  return "?";
}

const char* to_string(ChannelCorrelation::Case c) {
  switch (c) {
    case ChannelCorrelation::Case::kUncorrelated: return "uncorrelated";
    case ChannelCorrelation::Case::kSecondaryDropped: return "secondary dropped";
    case ChannelCorrelation::Case::kIllConditioned: return "ill-conditioned";
  }
  return "?";
}

void FrfOptions::validate(double ts) const {
  if (!(ts > 0.0) || !std::isfinite(ts))
    throw InputError(fmt::format("sample time: {} s must be finite and > 0", ts));
  const double nyquist = 0.5 / ts;
  if (!(from_hz > 0.0) || !std::isfinite(from_hz))
    throw InputError(fmt::format("from-hz: {} must be finite and > 0", from_hz));
  if (!(to_hz > from_hz) || !(to_hz < nyquist)) {
    throw InputError(fmt::format(
        "to-hz: {} Hz must lie above from-hz ({} Hz) and below the records' Nyquist frequency "
        "({} Hz)",
        short_number(to_hz), short_number(from_hz), short_number(nyquist)));
  }
  if (points < 2) throw InputError(fmt::format("points: {} must be >= 2", points));
  if (windows < 1) throw InputError(fmt::format("windows: {} must be >= 1", windows));
  if (!(longest_window_s >= 0.0) || !(shortest_window_s >= 0.0))
    throw InputError("window lengths must be >= 0 s (0: chosen from the band)");
  if (longest_window_s > 0.0 && shortest_window_s > longest_window_s)
    throw InputError("the shortest window is longer than the longest");
  if (!(overlap >= 0.0 && overlap <= 0.9))
    throw InputError(fmt::format("overlap: {} must lie in [0, 0.9]", overlap));
  if (!(min_cycles >= 1.0) || !std::isfinite(min_cycles))
    throw InputError(fmt::format("min cycles: {} must be >= 1", min_cycles));
  if (!(resolution_cycles >= min_cycles) || !std::isfinite(resolution_cycles))
    throw InputError(fmt::format("resolution cycles: {} must be >= min cycles ({})",
                                 resolution_cycles, min_cycles));
  if (!(max_input_coherence > 0.0 && max_input_coherence <= 1.0))
    throw InputError("max input coherence must lie in (0, 1]");
  if (!(secondary_db >= 0.0)) throw InputError("secondary dB must be >= 0");
  if (!(coherence_threshold >= 0.0 && coherence_threshold <= 1.0))
    throw InputError("coherence threshold must lie in [0, 1]");
}

double FrfOptions::minimum_record_s() const {
  // A window given: it must fit in a record; chosen: two of them must.
  return (longest_window_s > 0.0 ? 1.0 : 2.0) * min_cycles / from_hz;
}

FrfResult estimate_frequency_responses(const FrfData& data, const FrfOptions& o) {
  o.validate(data.sample_time);
  const double ts = data.sample_time;
  const int nu = static_cast<int>(data.inputs.size());
  const int ny = static_cast<int>(data.outputs.size());
  const int nr = static_cast<int>(data.instruments.size());
  if (nu < 1 || ny < 1) throw InputError("frf: give at least one input and one output");
  if (nr > 0 && nr < nu) {
    throw InputError(fmt::format(
        "instruments: {} for {} inputs; the joint input-output method needs at least one "
        "injected excitation per input",
        nr, nu));
  }
  if (data.records.empty()) throw InputError("frf: no records");
  const int channels = nu + ny + nr;
  double longest_record_s = 0.0;
  std::vector<Eigen::MatrixXd> records;
  for (const Eigen::MatrixXd& r : data.records) {
    if (r.cols() != channels) {
      throw InputError(fmt::format("frf: a record has {} columns, expected {}", r.cols(), channels));
    }
    if (!r.allFinite()) throw InputError("frf: a record has a sample that is not finite");
    longest_record_s = std::max(longest_record_s, static_cast<double>(r.rows()) * ts);
    records.push_back(r);
    if (o.detrend) detrend_columns(records.back());
  }
  if (longest_record_s < o.minimum_record_s() * (1.0 - 1e-12)) {
    throw InputError(fmt::format(
        "the longest record lasts {} s; from-hz {} Hz needs at least {} s ({} of {} periods)",
        short_number(longest_record_s), short_number(o.from_hz),
        short_number(o.minimum_record_s()),
        o.longest_window_s > 0.0 ? "one window" : "two windows", short_number(o.min_cycles)));
  }

  FrfResult result;
  result.frequencies_hz = logspace(o.from_hz, o.to_hz, o.points);
  const std::vector<double>& f = result.frequencies_hz;
  const int nf = static_cast<int>(f.size());
  std::vector<CrossSpectra> spectra;
  for (const int samples : window_lengths(o, ts, longest_record_s)) {
    WelchWindow w;
    w.samples = samples;
    w.hop = std::max(1, static_cast<int>(std::lround(samples * (1.0 - o.overlap))));
    spectra.push_back(welch_cross_spectra(records, ts, w, f));
    FrfWindowSummary s;
    s.seconds = samples * ts;
    s.samples = samples;
    s.hop = w.hop;
    s.segments = spectra.back().segments;
    s.effective_averages = spectra.back().effective_averages;
    s.from_hz = (result.windows.empty() ? o.min_cycles : o.resolution_cycles) / s.seconds;
    result.windows.push_back(s);
  }
  const int nw = static_cast<int>(spectra.size());
  const auto used = [&](int w, int i) {
    return spectra[static_cast<std::size_t>(w)].segments > 0 &&
           f[static_cast<std::size_t>(i)] >= result.windows[static_cast<std::size_t>(w)].from_hz *
                                                  (1.0 - 1e-12);
  };

  // The correlation checks, averaged over every window at every grid point it is used at.
  const std::vector<int> inputs = range(0, nu);
  const std::vector<int> outputs = range(nu, ny);
  const std::vector<int> instruments = range(nu + ny, nr);
  std::set<int> dropped;
  const auto check = [&](const std::vector<int>& set, const std::vector<std::string>& names,
                         const char* label, bool may_drop) {
    for (std::size_t a = 0; a < set.size(); ++a) {
      for (std::size_t b = a + 1; b < set.size(); ++b) {
        double coherence = 0.0, db = 0.0;
        int n = 0;
        for (int w = 0; w < nw; ++w) {
          for (int i = 0; i < nf; ++i) {
            if (!used(w, i)) continue;
            const Eigen::MatrixXcd& g = spectra[static_cast<std::size_t>(w)].g[static_cast<std::size_t>(i)];
            const double c = ordinary_coherence(g, set[a], set[b]);
            const double gaa = g(set[a], set[a]).real(), gbb = g(set[b], set[b]).real();
            if (!std::isfinite(c)) continue;
            coherence += c;
            db += 10.0 * std::log10(gbb / gaa);
            ++n;
          }
        }
        ChannelCorrelation cc;
        cc.set = label;
        const bool b_weaker = n == 0 || db <= 0.0;
        cc.primary = names[b_weaker ? a : b];
        cc.secondary = names[b_weaker ? b : a];
        cc.mean_coherence = n > 0 ? coherence / n : kNaN;
        cc.secondary_db = n > 0 ? -std::abs(db / n) : kNaN;
        if (n > 0 && cc.mean_coherence >= o.max_input_coherence) {
          if (may_drop && -cc.secondary_db >= o.secondary_db) {
            cc.result = ChannelCorrelation::Case::kSecondaryDropped;
            dropped.insert(set[b_weaker ? b : a]);
          } else {
            cc.result = ChannelCorrelation::Case::kIllConditioned;
          }
        }
        result.correlations.push_back(cc);
      }
    }
  };
  const bool jio = nr > 0;
  check(inputs, data.inputs, "inputs", !jio);
  if (jio) check(instruments, data.instruments, "instruments", false);

  std::vector<int> kept;
  for (const int i : inputs)
    if (!dropped.count(i)) kept.push_back(i);
  const FrfMethod method =
      jio ? FrfMethod::kJio : kept.size() > 1 ? FrfMethod::kMimo : FrfMethod::kSiso;

  // Per window, per grid point: every pair's estimate.
  const std::size_t npairs = static_cast<std::size_t>(nu) * static_cast<std::size_t>(ny);
  std::vector<std::vector<std::vector<WindowEstimate>>> estimates(
      npairs, std::vector<std::vector<WindowEstimate>>(static_cast<std::size_t>(nf)));
  for (int w = 0; w < nw; ++w) {
    const CrossSpectra& s = spectra[static_cast<std::size_t>(w)];
    for (int i = 0; i < nf; ++i) {
      if (!used(w, i)) continue;
      const Eigen::MatrixXcd& g = s.g[static_cast<std::size_t>(i)];
      if (jio) {
        const JointInputOutputResponse r =
            joint_input_output(g, instruments, inputs, outputs, s.effective_averages);
        for (int a = 0; a < nu; ++a)
          for (int j = 0; j < ny; ++j)
            estimates[static_cast<std::size_t>(a * ny + j)][static_cast<std::size_t>(i)].push_back(
                {r.h(a, j), r.coherence(a, j), r.random_error(a, j)});
      } else {
        const ConditionedResponse r = condition_on_inputs(g, kept, outputs, s.effective_averages);
        for (std::size_t k = 0; k < kept.size(); ++k)
          for (int j = 0; j < ny; ++j)
            estimates[static_cast<std::size_t>(kept[k] * ny + j)][static_cast<std::size_t>(i)]
                .push_back({r.h(static_cast<Eigen::Index>(k), j),
                            r.partial_coherence(static_cast<Eigen::Index>(k), j),
                            r.random_error(static_cast<Eigen::Index>(k), j)});
      }
    }
  }

  for (int a = 0; a < nu; ++a) {
    for (int j = 0; j < ny; ++j) {
      FrfPair p;
      p.input = data.inputs[static_cast<std::size_t>(a)];
      p.output = data.outputs[static_cast<std::size_t>(j)];
      p.method = dropped.count(a) ? FrfMethod::kNotIdentified : method;
      if (p.method == FrfMethod::kNotIdentified) {
        for (const ChannelCorrelation& c : result.correlations) {
          if (c.secondary == p.input && c.result == ChannelCorrelation::Case::kSecondaryDropped) {
            p.note = fmt::format(
                "input {} is correlated with {} (mean coherence {}) and {} dB below it: dropped "
                "as the secondary input",
                p.input, c.primary, short_number(c.mean_coherence, 3),
                short_number(-c.secondary_db, 3));
            break;
          }
        }
      } else if (p.method == FrfMethod::kSiso && nu > 1) {
        std::vector<std::string> others;
        for (const int d : dropped) others.push_back(data.inputs[static_cast<std::size_t>(d)]);
        p.note = fmt::format("SISO: the correlated secondary input(s) {} dropped", pair_list(others));
      } else if (!jio) {
        for (const ChannelCorrelation& c : result.correlations) {
          if (c.result == ChannelCorrelation::Case::kIllConditioned &&
              (c.primary == p.input || c.secondary == p.input)) {
            p.note = fmt::format(
                "inputs {} and {} are correlated (mean coherence {}) and within {} dB: the MIMO "
                "solution is ill-conditioned; records with less correlated inputs, or the "
                "injected excitations (--instruments), give a better one",
                c.primary, c.secondary, short_number(c.mean_coherence, 3),
                short_number(o.secondary_db, 3));
            break;
          }
        }
      }
      p.coherent_from_hz = kNaN;
      p.coherent_to_hz = kNaN;
      for (int i = 0; i < nf; ++i) {
        const WindowEstimate c =
            p.method == FrfMethod::kNotIdentified
                ? WindowEstimate{{kNaN, kNaN}, kNaN, kNaN}
                : composite_estimate(
                      estimates[static_cast<std::size_t>(a * ny + j)][static_cast<std::size_t>(i)]);
        p.h.push_back(c.h);
        p.coherence.push_back(c.coherence);
        p.random_error.push_back(c.random_error);
        if (c.coherence > o.coherence_threshold) {
          if (p.coherent_points == 0) p.coherent_from_hz = f[static_cast<std::size_t>(i)];
          p.coherent_to_hz = f[static_cast<std::size_t>(i)];
          ++p.coherent_points;
        }
      }
      result.pairs.push_back(std::move(p));
    }
  }
  for (int w = 0; w < nw; ++w) {
    if (result.windows[static_cast<std::size_t>(w)].segments == 0) {
      result.notes.push_back(fmt::format("the {} s window fits in no record: not used",
                                         short_number(result.windows[static_cast<std::size_t>(w)].seconds)));
    }
  }
  return result;
}

std::vector<double> unwrapped_phase_deg(const std::vector<std::complex<double>>& h) {
  std::vector<double> out(h.size(), kNaN);
  bool started = false;
  double previous = 0.0;
  for (std::size_t i = 0; i < h.size(); ++i) {
    if (!std::isfinite(h[i].real()) || !std::isfinite(h[i].imag())) continue;
    double p = std::arg(h[i]) * kRadToDeg;
    if (started) p -= 360.0 * std::round((p - previous) / 360.0);
    out[i] = p;
    previous = p;
    started = true;
  }
  return out;
}

}  // namespace aerotune
