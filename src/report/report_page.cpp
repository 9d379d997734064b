#include "aerotune/report/report_page.hpp"

#include <fmt/format.h>

#include <cstdlib>

#include "aerotune/core/error.hpp"
#include "report/report_assets.hpp"

namespace aerotune {

namespace {

std::string html_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

// Inside <script>, "</" could close the element: JSON and JavaScript both
// read "<\/" as "</".
std::string script_safe(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    out += s[i];
    if (s[i] == '<' && i + 1 < s.size() && s[i + 1] == '/') out += '\\';
  }
  return out;
}

std::string attribute(const std::string& tag, const std::string& name) {
  const std::string key = name + "=\"";
  const auto at = tag.find(key);
  if (at == std::string::npos) return "";
  const auto end = tag.find('"', at + key.size());
  return end == std::string::npos ? "" : tag.substr(at + key.size(), end - at - key.size());
}

std::string html_unescape(const std::string& s) {
  static const std::pair<const char*, char> kEntities[] = {
      {"&amp;", '&'}, {"&lt;", '<'}, {"&gt;", '>'}, {"&quot;", '"'}, {"&#39;", '\''}};
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    char c = s[i];
    if (c == '&') {
      for (const auto& [entity, value] : kEntities) {
        const std::string e(entity);
        if (s.compare(i, e.size(), e) == 0) {
          c = value;
          i += e.size() - 1;
          break;
        }
      }
    }
    out += c;
  }
  return out;
}

std::string percent_decode(const std::string& s) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '%' && i + 2 < s.size()) {
      out += static_cast<char>(std::strtol(s.substr(i + 1, 2).c_str(), nullptr, 16));
      i += 2;
    } else {
      out += s[i];
    }
  }
  return out;
}

}  // namespace

std::string charting_library() { return std::string(report_detail::kPlotlyPackage) + " (MIT)"; }

std::string report_page_html(const nlohmann::ordered_json& data, const std::string& title) {
  std::string out;
  out += "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n";
  out += "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n";
  out += "<meta name=\"generator\" content=\"aerotune report\">\n";
  out += fmt::format("<title>{}</title>\n", html_escape(title));
  out += "<style>\n";
  out += report_detail::kPageCss;
  out += "</style>\n";
  out += fmt::format("<!-- {}, embedded; its licence:\n{}-->\n", report_detail::kPlotlyPackage,
                     report_detail::kPlotlyLicense);
  out += "<script>\n";
  out += script_safe(report_detail::kPlotlyJs);
  out += "\n</script>\n</head>\n<body>\n<main id=\"report\"><noscript>This report draws its "
         "figures with JavaScript; its data is in the aerotune-data element.</noscript></main>\n";
  out += "<script type=\"application/json\" id=\"aerotune-data\">";
  out += script_safe(data.dump());
  out += "</script>\n<script>\n";
  out += script_safe(report_detail::kPageJs);
  out += "</script>\n</body>\n</html>\n";
  return out;
}

std::vector<SvgFigure> extract_svg_figures(const std::string& dom) {
  const auto status = dom.find("id=\"aerotune-svg-status\"");
  if (status == std::string::npos) {
    throw NumericalError("report: the page did not finish drawing its figures as SVG");
  }
  const auto tag_begin = dom.rfind('<', status);
  const std::string tag = dom.substr(tag_begin, dom.find('>', status) - tag_begin);
  const std::string error = attribute(tag, "data-error");
  if (!error.empty()) throw NumericalError("report: the page failed to make SVG: " + html_unescape(error));
  const int expected = std::atoi(attribute(tag, "data-count").c_str());
  std::vector<SvgFigure> out;
  const std::string open = "<pre class=\"aerotune-svg\"";
  for (auto at = dom.find(open); at != std::string::npos; at = dom.find(open, at + 1)) {
    const auto close = dom.find('>', at);
    const auto end = dom.find("</pre>", close);
    if (close == std::string::npos || end == std::string::npos) break;
    const std::string head = dom.substr(at, close - at);
    out.push_back({attribute(head, "data-figure"), percent_decode(html_unescape(dom.substr(close + 1, end - close - 1)))});
  }
  if (static_cast<int>(out.size()) != expected) {
    throw NumericalError(fmt::format("report: the page drew {} figures but gave {} as SVG", expected, out.size()));
  }
  return out;
}

}  // namespace aerotune
