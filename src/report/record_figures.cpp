#include "aerotune/report/record_figures.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numeric>

#include "aerotune/core/error.hpp"
#include "aerotune/core/text.hpp"
#include "aerotune/io/csv_table.hpp"
#include "report/figure.hpp"

namespace aerotune {

namespace {

using report_detail::Json;
using report_detail::make_figure;
using report_detail::make_panel;
using report_detail::make_point;
using report_detail::make_series;

std::vector<double> column(const CsvTable& t, std::size_t c) {
  const Eigen::VectorXd& v = t.columns[c];
  return std::vector<double>(v.data(), v.data() + v.size());
}

std::vector<double> pick(const std::vector<double>& v, const std::vector<std::size_t>& rows) {
  std::vector<double> out;
  for (std::size_t r : rows) out.push_back(v[r]);
  return out;
}

std::string file_name(const std::string& path) { return std::filesystem::path(path).filename().string(); }

bool has_column(const CsvTable& t, const std::string& name) {
  return std::any_of(t.header.begin(), t.header.end(), [&](const CsvColumn& c) { return c.name == name; });
}

std::string unit_of(const CsvTable& t, const std::string& name) {
  for (const CsvColumn& c : t.header) {
    if (c.name == name) return c.unit;
  }
  return "";
}

// A long record drawn with at most 2 * buckets points: in each of `buckets`
// equal runs of samples its smallest and its largest, in time order, so
// every peak (a saturation, a spike) stays on the plot.
constexpr std::size_t kBuckets = 600;
Json record_series(const std::string& name, const std::string& group, const std::string& role,
                   const std::vector<double>& t, const std::vector<double>& y) {
  if (t.size() <= 2 * kBuckets) return make_series(name, group, role, t, y);
  std::vector<double> tx, yx;
  for (std::size_t b = 0; b < kBuckets; ++b) {
    const std::size_t begin = b * t.size() / kBuckets, end = (b + 1) * t.size() / kBuckets;
    std::size_t lo = begin, hi = begin;
    for (std::size_t k = begin; k < end; ++k) {
      if (y[k] < y[lo]) lo = k;
      if (y[k] > y[hi]) hi = k;
    }
    for (std::size_t k : {std::min(lo, hi), std::max(lo, hi)}) {
      if (!tx.empty() && tx.back() == t[k]) continue;
      tx.push_back(t[k]);
      yx.push_back(y[k]);
    }
  }
  return make_series(name, group, role, tx, yx);
}

Json with_mode(Json series, const char* mode) {
  series["mode"] = mode;
  return series;
}

}  // namespace

nlohmann::ordered_json sweep_figure(const std::string& path, const Architecture& architecture, int index) {
  CsvRequest request;
  request.numbers = {"wn_hz"};
  request.optional_numbers = {"t90_ref_s", "worst_value", "peak_actuator"};
  for (int m = 0; m < architecture.num_models(); ++m) {
    request.optional_numbers.push_back("t90_s_" + architecture.model_name(m));
  }
  request.text = {"axis", "phase", "worst_goal", "ok", "stopped_by"};
  const CsvTable table = read_csv_columns(path, request);
  const std::vector<double> wn = column(table, 0), t90_ref = column(table, 1),
                            worst = column(table, 2), peak = column(table, 3);
  const auto& axis = table.text[0];
  const auto& worst_goal = table.text[2];
  const auto& ok = table.text[3];
  const auto& stopped_by = table.text[4];
  for (std::size_t r = 0; r < ok.size(); ++r) {
    if (ok[r] != "true" && ok[r] != "false") {
      throw InputError(fmt::format("{}:{}: column 'ok': '{}' is not true or false", path,
                                   table.lines[r], ok[r]));
    }
  }
  std::vector<std::string> axes;
  for (const std::string& a : axis) {
    if (std::find(axes.begin(), axes.end(), a) == axes.end()) axes.push_back(a);
  }
  Json figure = make_figure(fmt::format("sweep-{}", index), fmt::format("Command-filter sweep ({})", file_name(path)),
                            "sweep",
                            "Each axis's command-filter wn against the achieved t90 (per model; the "
                            "filter's own dashed), the peak actuator fraction of a large step and the "
                            "worst hard goal; the highest good wn (the stop) is marked, failed steps crossed.",
                            3);
  for (const std::string& a : axes) {
    std::vector<std::size_t> rows;
    for (std::size_t r = 0; r < axis.size(); ++r) {
      if (axis[r] == a) rows.push_back(r);
    }
    std::sort(rows.begin(), rows.end(), [&](std::size_t i, std::size_t j) { return wn[i] < wn[j]; });
    const std::vector<double> x = pick(wn, rows);
    // The stop: the highest good wn; the failures beside it.
    int stop = -1;
    for (std::size_t i = 0; i < rows.size(); ++i) {
      if (ok[rows[i]] == "true") stop = static_cast<int>(i);
    }
    Json t90 = make_panel(fmt::format("{}: t90", a), {"command filter wn (Hz)", false}, {"t90 (s)", false});
    Json act = make_panel(fmt::format("{}: peak actuator", a), {"command filter wn (Hz)", false},
                          {"peak actuator (fraction of range)", false});
    Json goal = make_panel(fmt::format("{}: worst hard goal", a), {"command filter wn (Hz)", false},
                           {"worst hard goal value", false});
    for (int m = 0; m < architecture.num_models(); ++m) {
      const std::string& model = architecture.model_name(m);
      t90["series"].push_back(
          with_mode(make_series(model, model, "measured", x, pick(column(table, 4 + static_cast<std::size_t>(m)), rows)),
                    "lines+markers"));
    }
    t90["series"].push_back(make_series("command filter's own t90", "reference", "reference", x, pick(t90_ref, rows)));
    act["series"].push_back(with_mode(make_series("peak actuator", "sweep", "measured", x, pick(peak, rows)), "lines+markers"));
    act["series"].push_back(make_series("actuator fully used", "limit", "limit", {x.front(), x.back()}, {1.0, 1.0}));
    const double top = std::max(1.0, report_detail::finite_max(worst, 1.0)) * 1.1;
    goal["series"].push_back(report_detail::bound_region("violates", {x.front(), x.back()}, {1.0, 1.0}, top));
    Json wv = with_mode(make_series("worst hard goal", "sweep", "measured", x, pick(worst, rows)), "lines+markers");
    Json names = Json::array();
    for (std::size_t r : rows) names.push_back(worst_goal[r]);
    wv["labels"] = names;
    goal["series"].push_back(std::move(wv));
    goal["series"].push_back(make_series("bound", "bound", "bound", {x.front(), x.back()}, {1.0, 1.0}));
    // Each failed step crossed on the panel of what stopped it (hover for
    // why): the actuator, or a hard goal.
    for (const std::size_t r : rows) {
      if (ok[r] == "true") continue;
      const std::string why = stopped_by[r].empty() ? "not good" : stopped_by[r];
      Json cross = make_point("failed step", "failed", "worst", wn[r],
                              why == "actuator" ? peak[r] : worst[r],
                              fmt::format("{} Hz: stopped by {}", short_number(wn[r], 4), why));
      cross["hover_only"] = true;
      (why == "actuator" ? act : goal)["series"].push_back(std::move(cross));
    }
    if (stop >= 0) {
      const std::size_t r = rows[static_cast<std::size_t>(stop)];
      const std::string label = fmt::format("stop: {} Hz", short_number(wn[r], 4));
      double slowest = NAN;
      for (int m = 0; m < architecture.num_models(); ++m) {
        const double v = table.columns[4 + static_cast<std::size_t>(m)](static_cast<Eigen::Index>(r));
        if (std::isfinite(v)) slowest = std::isfinite(slowest) ? std::max(slowest, v) : v;
      }
      t90["series"].push_back(make_point("stop", "stop", "markers", wn[r], slowest, label));
      act["series"].push_back(make_point("stop", "stop", "markers", wn[r], peak[r], label));
      goal["series"].push_back(make_point("stop", "stop", "markers", wn[r], worst[r], label));
    } else {
      t90["notes"].push_back("no good step: even the first wn failed");
    }
    figure["panels"].push_back(std::move(t90));
    figure["panels"].push_back(std::move(act));
    figure["panels"].push_back(std::move(goal));
  }
  return figure;
}

nlohmann::ordered_json simulation_figure(const std::string& path, const Architecture& architecture,
                                         int index) {
  const Diagram& d = architecture.diagram();
  // The header first, to know which of the axes' signals the record has.
  const CsvTable header = read_csv_table(path, {"t"}, "t");
  struct AxisColumns {
    const AxisSpec* axis;
    std::vector<std::string> angle;     // command, reference, controlled (those present)
    std::vector<std::string> actuator;  // before and after the saturation (those present)
  };
  std::vector<AxisColumns> axes;
  std::vector<std::string> names;
  for (const AxisSpec& a : d.axes) {
    if (a.controlled.empty() || !has_column(header, a.controlled)) continue;
    AxisColumns ac{&a, {}, {}};
    for (const std::string* s : {&a.command, &a.reference, &a.controlled}) {
      if (!s->empty() && has_column(header, *s)) ac.angle.push_back(*s);
    }
    // The saturation's input: the block that drives the actuator.
    for (const BlockInstance& b : d.blocks) {
      if (b.block->type() == "saturation" && !b.output_signals.empty() && b.output_signals[0] == a.actuator &&
          !b.input_signals.empty() && has_column(header, b.input_signals[0])) {
        ac.actuator.push_back(b.input_signals[0]);
      }
    }
    if (!a.actuator.empty() && has_column(header, a.actuator)) ac.actuator.push_back(a.actuator);
    for (const auto& n : ac.angle) names.push_back(n);
    for (const auto& n : ac.actuator) names.push_back(n);
    axes.push_back(std::move(ac));
  }
  if (axes.empty()) {
    std::vector<std::string> wanted;
    for (const AxisSpec& a : d.axes) {
      if (!a.controlled.empty()) wanted.push_back(a.controlled);
    }
    throw InputError(fmt::format("{}:{}: header has no controlled variable of the spec's axes ({}); "
                                 "expected an `aerotune simulate -o` record",
                                 path, header.header_line, join(wanted, ", ")));
  }
  std::vector<std::string> request = {"t"};
  for (const auto& n : names) {
    if (std::find(request.begin(), request.end(), n) == request.end()) request.push_back(n);
  }
  const CsvTable table = read_csv_table(path, request, "t");
  const auto col = [&](const std::string& name) {
    const auto i = static_cast<std::size_t>(std::find(request.begin(), request.end(), name) - request.begin());
    return column(table, i);
  };
  const std::vector<double> t = col("t");
  Json figure = make_figure(fmt::format("simulation-{}", index), fmt::format("Simulation ({})", file_name(path)),
                            "simulation",
                            "The hybrid simulation's record: per axis the command, the reference and "
                            "the controlled variable, and the actuator command before and after the "
                            "saturation.",
                            2);
  for (const AxisColumns& ac : axes) {
    const std::string unit = unit_of(table, ac.axis->controlled);
    Json angle = make_panel(fmt::format("{}: command, reference and {}", ac.axis->name, ac.axis->controlled),
                            {"time (s)", false},
                            {unit.empty() ? ac.axis->controlled : fmt::format("{} ({})", ac.axis->controlled, unit), false});
    for (const std::string& n : ac.angle) {
      const char* role = n == ac.axis->controlled ? "measured" : (n == ac.axis->command ? "secondary" : "reference");
      angle["series"].push_back(record_series(n, n, role, t, col(n)));
    }
    Json act = make_panel(fmt::format("{}: actuator {}", ac.axis->name, ac.axis->actuator), {"time (s)", false},
                          {"actuator", false});
    for (const std::string& n : ac.actuator) {
      const bool after = n == ac.axis->actuator;
      act["series"].push_back(record_series(after ? n + " (after saturation)" : n + " (before saturation)", n,
                                            after ? "measured" : "secondary", t, col(n)));
    }
    figure["panels"].push_back(std::move(angle));
    figure["panels"].push_back(std::move(act));
  }
  return figure;
}

nlohmann::ordered_json fsf_figure(const std::string& path, int index) {
  const CsvTable header = read_csv_table(path, {"t", "step", "lower", "upper"}, "t");
  const bool designed = has_column(header, "designed");
  const CsvTable table = designed ? read_csv_table(path, {"t", "step", "lower", "upper", "designed"}, "t") : header;
  const std::vector<double> t = column(table, 0);
  Json figure = make_figure(fmt::format("fsf-{}", index), fmt::format("Step response from relay data ({})", file_name(path)),
                            "fsf",
                            "The closed loop's step response estimated from relay data (frequency-"
                            "sampling filters, generalised least squares) with its +-2 sigma band, "
                            "beside the designed response when the record has it.",
                            1);
  Json panel = make_panel("estimated step response", {"time (s)", false}, {"step response", false});
  panel["series"].push_back(report_detail::between("+-2 sigma", "band", "band", t, column(table, 2), column(table, 3)));
  panel["series"].push_back(make_series("estimate", "estimate", "measured", t, column(table, 1)));
  if (designed) panel["series"].push_back(make_series("designed", "designed", "reference", t, column(table, 4)));
  figure["panels"].push_back(std::move(panel));
  return figure;
}

}  // namespace aerotune
