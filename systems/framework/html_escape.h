#pragma once
/// HtmlEscape — text made safe inside HTML (and graphviz's HTML-like labels): & < > " escaped.
/// Used by the DOT output of LeafSystem and by the viewer's page.

#include <string>
#include <string_view>

namespace dac::systems {

inline std::string HtmlEscape(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

}  // namespace dac::systems
