// The design report as one self-contained HTML file: the page's data (JSON,
// docs/report.md) in a <script type="application/json" id="aerotune-data">,
// the charting library (plotly.js, MIT licence, embedded at build time from
// the npm package scripts/install-deps.sh installs) and the page's own
// script, which draws every figure from that data. Nothing is fetched when
// the file is opened.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace aerotune {

// The page for `data` ({"report": ..., "analysis": ..., "figures": [...],
// "goal_indices": [...]}); `title` goes in the <title>.
std::string report_page_html(const nlohmann::ordered_json& data, const std::string& title);

// The embedded charting library, e.g. "plotly.js-basic-dist-min 4.1.2 (MIT)".
std::string charting_library();

// Opened with this URL fragment, the page adds every drawn figure as SVG to
// the DOM once drawn (for a headless browser's --dump-dom).
inline constexpr const char* kSvgExportFragment = "aerotune-svg-export";

struct SvgFigure {
  std::string id;   // the figure's id ("goal-0", "loop-dlat", ...)
  std::string svg;  // a standalone SVG document
};

// The figures a page opened with kSvgExportFragment put in `dom` (the
// serialised DOM). Throws NumericalError when the page reported an error or
// did not finish.
std::vector<SvgFigure> extract_svg_figures(const std::string& dom);

}  // namespace aerotune
