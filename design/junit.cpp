// JUnit XML for the design-rule results (CI systems display one testcase per rule).
#include <sstream>

#include "core/xml.h"
#include "design/rules.h"

namespace tagforge::design {


std::string junitXml(const std::vector<RuleResult>& results, const std::string& suiteName) {
  size_t failures = 0;
  for (const auto& r : results) failures += r.pass ? 0 : 1;
  std::ostringstream os;
  const std::string suite = xmlEscape(suiteName);
  os << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  os << "<testsuites name=\"" << suite << "\" tests=\"" << results.size() << "\" failures=\"" << failures
     << "\" errors=\"0\">\n";
  os << "  <testsuite name=\"" << suite << "\" tests=\"" << results.size() << "\" failures=\"" << failures
     << "\" errors=\"0\" skipped=\"0\">\n";
  for (const auto& r : results) {
    os << "    <testcase classname=\"" << suite << "\" name=\"" << xmlEscape(r.id) << "\"";
    if (r.pass) {
      os << "/>\n";
    } else {
      os << ">\n      <failure message=\"" << xmlEscape(r.message) << "\" type=\"design-rule\">"
         << xmlEscape(r.message) << "</failure>\n    </testcase>\n";
    }
  }
  os << "  </testsuite>\n</testsuites>\n";
  return os.str();
}

}  // namespace tagforge::design
