#pragma once
// XML / HTML / SVG text and attribute escaping, shared by the JUnit writer, the layout drawings
// and the report.
#include <string>

namespace tagforge {

// Escapes & < > " ' and the whitespace controls (as character references, so attribute values
// keep their newlines); other control characters, not allowed in XML 1.0, become spaces.
std::string xmlEscape(const std::string& s);

}  // namespace tagforge
