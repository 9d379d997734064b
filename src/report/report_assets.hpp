// Text embedded at build time (cmake/EmbedText.cmake, from the files named
// in CMakeLists.txt): the charting library and its licence, the page's own
// script and style.
#pragma once

namespace aerotune::report_detail {

extern const char kPlotlyJs[];
extern const char kPlotlyLicense[];
extern const char kPlotlyPackage[];  // "name version"
extern const char kPageJs[];
extern const char kPageCss[];

}  // namespace aerotune::report_detail
