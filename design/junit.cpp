// JUnit XML for the design-rule results (CI systems display one testcase per rule).
#include <cctype>
#include <cstdio>
#include <sstream>

#include "core/xml.h"
#include "design/rules.h"

namespace tagforge::design {


namespace {
// A classname CI tools do not split into packages: letters, digits and '_' only.
std::string className(const std::string& suite) {
  std::string c;
  for (unsigned char ch : suite) c += std::isalnum(ch) ? static_cast<char>(ch) : '_';
  return c.empty() ? "tagforge_check" : c;
}
std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}
}  // namespace

// One testcase per rule, each with its time, its value / limit / unit as properties and its
// message as system-out (passing rules too), so a CI page shows the margin, not only the verdict.
std::string junitXml(const std::vector<RuleResult>& results, const std::string& suiteName) {
  size_t failures = 0;
  double total_s = 0.0;
  for (const auto& r : results) {
    failures += r.pass ? 0 : 1;
    total_s += r.time_s;
  }
  std::ostringstream os;
  const std::string suite = xmlEscape(suiteName);
  const std::string cls = xmlEscape(className(suiteName));
  os << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  os << "<testsuites name=\"" << suite << "\" tests=\"" << results.size() << "\" failures=\"" << failures
     << "\" errors=\"0\" time=\"" << num(total_s) << "\">\n";
  os << "  <testsuite name=\"" << suite << "\" tests=\"" << results.size() << "\" failures=\"" << failures
     << "\" errors=\"0\" skipped=\"0\" time=\"" << num(total_s) << "\">\n";
  for (const auto& r : results) {
    os << "    <testcase classname=\"" << cls << "\" name=\"" << xmlEscape(r.id) << "\" time=\"" << num(r.time_s) << "\">\n";
    os << "      <properties>\n";
    os << "        <property name=\"value\" value=\"" << num(r.value) << "\"/>\n";
    os << "        <property name=\"limit\" value=\"" << num(r.limit) << "\"/>\n";
    os << "        <property name=\"unit\" value=\"" << xmlEscape(r.unit) << "\"/>\n";
    os << "      </properties>\n";
    if (!r.pass)
      os << "      <failure message=\"" << xmlEscape(r.message) << "\" type=\"design-rule\">" << xmlEscape(r.message)
         << "</failure>\n";
    os << "      <system-out>" << xmlEscape(r.message) << "</system-out>\n";
    os << "    </testcase>\n";
  }
  os << "  </testsuite>\n</testsuites>\n";
  return os.str();
}

}  // namespace tagforge::design
