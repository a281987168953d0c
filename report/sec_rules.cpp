// The design-rule table: rules computed in-process (design::checkDesign with the options the
// caller chose) merged with the verdicts of a JUnit file from `tagforge check --junit`.
#include <map>

#include "core/error.h"
#include "report/sections.h"
#include "report/svg_plot.h"

namespace tagforge::report {

namespace {

std::string unescape(const std::string& s) {
  static const std::pair<const char*, char> ents[] = {{"&lt;", '<'}, {"&gt;", '>'}, {"&quot;", '"'}, {"&apos;", '\''},
                                                      {"&#39;", '\''}, {"&amp;", '&'}};
  std::string o;
  for (size_t i = 0; i < s.size();) {
    bool done = false;
    if (s[i] == '&')
      for (const auto& [e, c] : ents) {
        const std::string es = e;
        if (s.compare(i, es.size(), es) == 0) {
          o += c;
          i += es.size();
          done = true;
          break;
        }
      }
    if (!done) o += s[i++];
  }
  return o;
}

// The value of attribute `name` in the tag text [b, e); empty if absent.
std::string attr(const std::string& xml, size_t b, size_t e, const std::string& name) {
  const std::string key = " " + name + "=\"";
  const size_t p = xml.find(key, b);
  if (p == std::string::npos || p >= e) return "";
  const size_t q = xml.find('"', p + key.size());
  if (q == std::string::npos || q > e) return "";
  return unescape(xml.substr(p + key.size(), q - p - key.size()));
}

}  // namespace

std::vector<RuleRow> parseJunitRules(const std::string& xml, const std::string& file) {
  if (xml.find("<testsuites") == std::string::npos) throw InputError(file, "", "not a JUnit XML file (no <testsuites>)");
  std::vector<RuleRow> rows;
  size_t pos = 0;
  while ((pos = xml.find("<testcase ", pos)) != std::string::npos) {
    const size_t end = xml.find('>', pos);
    if (end == std::string::npos) throw InputError(file, "byte " + std::to_string(pos), "unterminated <testcase>");
    RuleRow r;
    r.id = attr(xml, pos, end, "name");
    if (r.id.empty()) throw InputError(file, "byte " + std::to_string(pos), "<testcase> without a name");
    r.origin = file;
    const bool selfClosing = xml[end - 1] == '/';
    r.pass = true;
    if (!selfClosing) {
      const size_t close = xml.find("</testcase>", end);
      if (close == std::string::npos) throw InputError(file, "byte " + std::to_string(pos), "no </testcase>");
      const size_t f = xml.find("<failure", end);
      if (f != std::string::npos && f < close) {
        r.pass = false;
        r.message = attr(xml, f, xml.find('>', f), "message");
      }
      // value / limit / unit properties and the system-out message (tagforge check since [ux]).
      std::string value, limit, unit;
      for (size_t p = xml.find("<property ", end); p != std::string::npos && p < close; p = xml.find("<property ", p + 1)) {
        const size_t pe = xml.find('>', p);
        const std::string name = attr(xml, p, pe, "name"), v = attr(xml, p, pe, "value");
        if (name == "value") value = v;
        else if (name == "limit") limit = v;
        else if (name == "unit") unit = v;
      }
      if (!value.empty()) r.value = value + (unit.empty() ? "" : " " + unit);
      if (!limit.empty()) r.limit = limit + (unit.empty() ? "" : " " + unit);
      const size_t so = xml.find("<system-out>", end);
      if (r.message.empty() && so != std::string::npos && so < close) {
        const size_t b = so + 12, e = xml.find("</system-out>", b);
        if (e != std::string::npos && e <= close) r.message = unescape(xml.substr(b, e - b));
      }
      pos = close;
    } else {
      pos = end;
    }
    rows.push_back(r);
  }
  return rows;
}

std::vector<RuleRow> mergeRules(const std::vector<design::RuleResult>& computed, const std::vector<RuleRow>& junit) {
  std::vector<RuleRow> out;
  std::map<std::string, const RuleRow*> byId;
  for (const auto& j : junit) byId[j.id] = &j;
  std::map<std::string, bool> seen;
  for (const auto& c : computed) {
    RuleRow r{c.id, c.pass, fmtNum(c.value, 5) + (c.unit.empty() ? "" : " " + c.unit),
              fmtNum(c.limit, 5) + (c.unit.empty() ? "" : " " + c.unit), c.message, "computed for this report"};
    if (auto it = byId.find(c.id); it != byId.end() && it->second->pass != c.pass) {
      // Disagreement: show the JUnit verdict (it may have used other options) and say so.
      r.pass = it->second->pass;
      r.origin = it->second->origin + " (this report's recomputation: " + (c.pass ? "pass" : "FAIL") + ")";
      if (!it->second->message.empty()) r.message = it->second->message;
    }
    seen[c.id] = true;
    out.push_back(r);
  }
  for (const auto& j : junit)
    if (!seen.count(j.id)) out.push_back(j);
  return out;
}

Section rulesSection(const std::vector<RuleRow>& rows, const std::string& note) {
  Section s{"rules", "Design rules", {}};
  s.blocks.reserve(2);
  int fails = 0;
  Table t{{"rule", "verdict", "value", "limit", "message", "source"}, {}, {}, note};
  for (const auto& r : rows) {
    fails += r.pass ? 0 : 1;
    t.rows.push_back({r.id, r.pass ? "pass" : "FAIL", r.value, r.limit, r.message, r.origin});
    t.row_class.push_back(r.pass ? "pass" : "fail");
  }
  s.add(Paragraph{std::to_string(fails) + " of " + std::to_string(rows.size()) + " rules fail."});
  s.add(std::move(t));
  return s;
}

}  // namespace tagforge::report
