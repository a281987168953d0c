#include "report/document.h"

#include "report/svg_plot.h"

namespace tagforge::report {

namespace {

const char* kCss = R"(body{font-family:sans-serif;margin:24px auto;max-width:1000px;color:#111;line-height:1.4}
h1{font-size:24px;border-bottom:2px solid #333;padding-bottom:4px}
h2{font-size:19px;margin-top:32px;border-bottom:1px solid #bbb;padding-bottom:2px}
figure{margin:16px 0;page-break-inside:avoid;break-inside:avoid}
figcaption{font-size:13px;color:#333;margin-top:4px;max-width:900px}
table{border-collapse:collapse;font-size:13px;margin:12px 0}
th,td{border:1px solid #bbb;padding:3px 8px;text-align:left;vertical-align:top}
th{background:#eee}
tr.pass td:first-child{background:#d8f0d8}
tr.fail td:first-child{background:#f6d0d0}
caption{caption-side:bottom;text-align:left;font-size:13px;color:#333;padding-top:4px}
.inputs{font-size:13px;color:#333}
nav ol{font-size:14px}
svg{max-width:100%;height:auto}
@media print{body{margin:0;max-width:none}h2{page-break-before:auto}}
)";

}  // namespace

std::string renderHtml(const Document& doc) {
  std::string o;
  o += "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n";
  o += "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n";
  o += "<title>" + escapeXml(doc.title) + "</title>\n<style>\n" + kCss + "</style>\n</head>\n<body>\n";
  o += "<h1>" + escapeXml(doc.title) + "</h1>\n<p class=\"inputs\">Inputs: ";
  for (size_t i = 0; i < doc.inputs.size(); ++i) o += (i ? ", " : "") + std::string("<code>") + escapeXml(doc.inputs[i]) + "</code>";
  o += ". Written by tagforge " + escapeXml(doc.tool_version) + ".</p>\n";
  o += "<nav><ol>\n";
  for (const auto& s : doc.sections) o += "<li>" + escapeXml(s.heading) + "</li>\n";
  o += "</ol></nav>\n";
  int fig = 0;
  for (const auto& s : doc.sections) {
    o += "<section id=\"" + escapeXml(s.id) + "\">\n<h2>" + escapeXml(s.heading) + "</h2>\n";
    for (const auto& b : s.blocks) {
      if (const auto* p = std::get_if<Paragraph>(&b)) {
        o += "<p>" + escapeXml(p->text) + "</p>\n";
      } else if (const auto* t = std::get_if<Table>(&b)) {
        o += "<table>\n";
        if (!t->caption.empty()) o += "<caption>" + escapeXml(t->caption) + "</caption>\n";
        o += "<thead><tr>";
        for (const auto& h : t->header) o += "<th>" + escapeXml(h) + "</th>";
        o += "</tr></thead>\n<tbody>\n";
        for (size_t r = 0; r < t->rows.size(); ++r) {
          const std::string cls = r < t->row_class.size() ? t->row_class[r] : "";
          o += cls.empty() ? "<tr>" : "<tr class=\"" + escapeXml(cls) + "\">";
          for (const auto& c : t->rows[r]) o += "<td>" + escapeXml(c) + "</td>";
          o += "</tr>\n";
        }
        o += "</tbody>\n</table>\n";
      } else if (const auto* f = std::get_if<Figure>(&b)) {
        ++fig;
        o += "<figure>\n" + f->svg + "<figcaption><b>Figure " + std::to_string(fig) + ".</b> " + escapeXml(f->caption) +
             "</figcaption>\n</figure>\n";
      }
    }
    o += "</section>\n";
  }
  o += "</body>\n</html>\n";
  return o;
}

size_t figureCount(const Document& doc) {
  size_t n = 0;
  for (const auto& s : doc.sections)
    for (const auto& b : s.blocks) n += std::holds_alternative<Figure>(b) ? 1 : 0;
  return n;
}

}  // namespace tagforge::report
