// The page: self-contained (the library and the data inside it, nothing
// that closes its script elements early), and the SVG the page puts in its
// DOM read back.
#include "aerotune/report/report_page.hpp"

#include <gtest/gtest.h>

#include "aerotune/core/error.hpp"

namespace aerotune {
namespace {

using Json = nlohmann::ordered_json;

TEST(ReportPage, CarriesTheLibraryTheDataAndNoExternalReference) {
  Json data = {{"report", {{"spec_name", "x</script><b>"}}}, {"figures", Json::array()}};
  const std::string html = report_page_html(data, "a <title> & more");
  EXPECT_NE(html.find("<title>a &lt;title&gt; &amp; more</title>"), std::string::npos);
  EXPECT_NE(html.find("plotly.js (basic - minified) v"), std::string::npos);
  EXPECT_NE(html.find("MIT License"), std::string::npos);
  // The data's "</script>" cannot end the element: JSON reads "<\/" as "</".
  const auto at = html.find("id=\"aerotune-data\">");
  ASSERT_NE(at, std::string::npos);
  const auto end = html.find("</script>", at);
  const std::string embedded = html.substr(at + 19, end - at - 19);
  EXPECT_EQ(Json::parse(embedded), data);
  // Nothing is loaded from elsewhere.
  EXPECT_EQ(html.find("<script src"), std::string::npos);
  EXPECT_EQ(html.find("<link"), std::string::npos);
  EXPECT_EQ(charting_library().rfind("plotly.js-basic-dist-min 4.1.", 0), 0u) << charting_library();
}

TEST(ReportPage, SvgFiguresReadBackFromTheDom) {
  const std::string dom =
      "<html><body><pre class=\"aerotune-svg\" hidden=\"hidden\" data-figure=\"goal-0\">"
      "%3Csvg%20a%3D%22b%22%3E%26amp%3B%3C%2Fsvg%3E</pre>"
      "<pre class=\"aerotune-svg\" hidden=\"hidden\" data-figure=\"loop-dlat\">%3Csvg%3E%3C%2Fsvg%3E</pre>"
      "<div id=\"aerotune-svg-status\" hidden=\"hidden\" data-count=\"2\" data-done=\"true\"></div></body></html>";
  const auto figures = extract_svg_figures(dom);
  ASSERT_EQ(figures.size(), 2u);
  EXPECT_EQ(figures[0].id, "goal-0");
  EXPECT_EQ(figures[0].svg, "<svg a=\"b\">&amp;</svg>");
  EXPECT_EQ(figures[1].id, "loop-dlat");
}

TEST(ReportPage, AnUnfinishedOrFailedExportIsAnError) {
  EXPECT_THROW(extract_svg_figures("<html></html>"), NumericalError);
  EXPECT_THROW(extract_svg_figures("<div id=\"aerotune-svg-status\" data-error=\"boom\"></div>"), NumericalError);
  // The page's error text comes back unescaped, each entity once.
  try {
    extract_svg_figures("<div id=\"aerotune-svg-status\" data-error=\"x &lt;y&gt; &quot;z&quot; &#39;w&#39; &amp;amp;\"></div>");
    ADD_FAILURE() << "no error";
  } catch (const NumericalError& e) {
    EXPECT_EQ(std::string(e.what()), "report: the page failed to make SVG: x <y> \"z\" 'w' &amp;");
  }
  // Fewer figures than the page drew.
  EXPECT_THROW(extract_svg_figures("<div id=\"aerotune-svg-status\" data-count=\"3\" data-done=\"true\"></div>"),
               NumericalError);
}

}  // namespace
}  // namespace aerotune
