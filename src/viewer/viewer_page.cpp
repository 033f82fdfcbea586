// The viewer page: the HTML template and the bundled script (three.js + viewer/src/viewer.js),
// compiled in at build time (see cmake/PlanemapViewerPage.cmake), with the scene's data.

#include <string>
#include <utility>
#include <vector>

#include "planemap/error.hpp"
#include "planemap/viewer.hpp"

namespace planemap {
namespace viewer_detail {
// Defined in the generated viewer_page_assets.cpp (empty when the build had no node / node_modules).
extern const bool kPageBuilt;
extern const char* const kPageTemplate;
extern const std::size_t kPageTemplateSize;
extern const char* const kPageScript;
extern const std::size_t kPageScriptSize;
}  // namespace viewer_detail

namespace {

std::string html_escape(std::string_view text) {
  std::string out;
  for (const char c : text) {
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

// Fills the template's markers, which stand in this order, so that no filled-in text is searched.
std::string fill(std::string_view page, const std::vector<std::pair<std::string_view, std::string_view>>& parts) {
  std::string out;
  std::size_t from = 0;
  for (const auto& [marker, text] : parts) {
    const std::size_t at = page.find(marker, from);
    if (at == std::string_view::npos) throw Error("viewer page template has no " + std::string(marker) + " (in order)");
    out.append(page.substr(from, at - from));
    out.append(text);
    from = at + marker.size();
  }
  out.append(page.substr(from));
  return out;
}

}  // namespace

bool viewer_page_available() noexcept { return viewer_detail::kPageBuilt; }

std::string viewer_html(std::string_view scene_json, std::string_view title) {
  if (!viewer_page_available()) {
    throw Error(
        "this planemap was built without the viewer page: node or viewer/node_modules were missing at build time "
        "(run `bash scripts/install-deps.sh`, or `npm ci` in viewer/, then rebuild)");
  }
  const std::string_view page(viewer_detail::kPageTemplate, viewer_detail::kPageTemplateSize);
  // Inside <script type="application/json">, "</" would end the element: JSON allows "<\/".
  std::string data;
  data.reserve(scene_json.size());
  for (std::size_t i = 0; i < scene_json.size(); ++i) {
    data += scene_json[i];
    if (scene_json[i] == '<' && i + 1 < scene_json.size() && scene_json[i + 1] == '/') data += '\\';
  }
  const std::string escaped_title = html_escape(title);
  return fill(page, {{"<!--PLANEMAP_TITLE-->", escaped_title},
                     {"<!--PLANEMAP_DATA-->", data},
                     {"<!--PLANEMAP_SCRIPT-->", std::string_view(viewer_detail::kPageScript, viewer_detail::kPageScriptSize)}});
}

}  // namespace planemap
