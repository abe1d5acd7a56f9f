#include "dac/systems/visualization/viewer_page.h"

#include <stdexcept>
#include <string>

#include "dac/systems/framework/html_escape.h"
#include "dac/systems/visualization/internal/web_assets.h"

namespace dac::visualization {

namespace {

std::string_view WebAsset(std::string_view name) {
  const systems::EmbeddedFile* f = systems::FindEmbeddedFile(internal::WebAssets(), name);
  if (f == nullptr) throw std::logic_error("viewer: no page file '" + std::string(name) + "'");
  return f->bytes;
}

void ReplaceAll(std::string* s, std::string_view from, std::string_view to);

// viewer.html with its "<!--DAC_TITLE-->"s replaced by `title` (HTML text) and its one
// "<!--DAC_SCRIPTS-->" by `scripts`.
std::string WithScripts(std::string_view scripts, std::string_view title) {
  static constexpr std::string_view kMarker = "<!--DAC_SCRIPTS-->";
  std::string page(ViewerHtml());
  ReplaceAll(&page, "<!--DAC_TITLE-->", title);
  const std::size_t at = page.find(kMarker);
  if (at == std::string::npos) throw std::logic_error("viewer.html has no <!--DAC_SCRIPTS-->");
  page.replace(at, kMarker.size(), scripts);
  return page;
}

void ReplaceAll(std::string* s, std::string_view from, std::string_view to) {
  for (std::size_t at = s->find(from); at != std::string::npos;
       at = s->find(from, at + to.size())) {
    s->replace(at, from.size(), to);
  }
}

}  // namespace

std::string_view ViewerHtml() { return WebAsset("viewer.html"); }
std::string_view ViewerJs() { return WebAsset("viewer.js"); }
std::string_view ThreeJs() { return WebAsset("three.min.js"); }
std::string_view OrbitControlsJs() { return WebAsset("OrbitControls.js"); }

std::string EscapeScriptText(std::string_view text) {
  std::string s(text);
  // Inside a string or a regular expression "<\/" means "</"; three.js and viewer.js have
  // neither sequence outside of those.
  ReplaceAll(&s, "</script", "<\\/script");
  ReplaceAll(&s, "</SCRIPT", "<\\/SCRIPT");
  ReplaceAll(&s, "<!--", "<\\!--");
  return s;
}

std::string LivePage() {
  std::string page = WithScripts(
      "<script src=\"three.min.js\"></script>\n"
      "<script src=\"OrbitControls.js\"></script>\n"
      "<script src=\"viewer.js\"></script>",
      "dac viewer (live)");
  return page;
}

std::string ReplayPage(std::string_view title, std::string_view header_json,
                       std::string_view payload_base64) {
  std::string scripts;
  scripts.reserve(header_json.size() + payload_base64.size() + ThreeJs().size() +
                  OrbitControlsJs().size() + 100000);
  scripts += "<script type=\"application/json\" id=\"dac-replay-data\">";
  scripts += header_json;
  scripts += "</script>\n<script type=\"application/octet-stream\" id=\"dac-replay-payload\">";
  scripts += payload_base64;
  scripts += "</script>\n<script>";
  scripts += EscapeScriptText(ThreeJs());
  scripts += "</script>\n<script>";
  scripts += EscapeScriptText(OrbitControlsJs());
  scripts += "</script>\n<script>";
  scripts += EscapeScriptText(ViewerJs());
  scripts += "</script>";
  return WithScripts(scripts, systems::HtmlEscape(title));
}

}  // namespace dac::visualization
