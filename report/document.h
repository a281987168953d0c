#pragma once
// The report's document model and its one HTML renderer: a title, the inputs, and sections of
// paragraphs, tables and figures (inline SVG from svg_plot.h with a caption). The page is
// self-contained: inline CSS, no scripts, no fonts, no links to anything outside the file.
#include <string>
#include <variant>
#include <vector>

namespace tagforge::report {

struct Paragraph {
  std::string text;  // plain text (escaped when rendered)
};
struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::vector<std::string> row_class;  // per row: "" | "pass" | "fail" (colours the row)
  std::string caption;
};
struct Figure {
  std::string svg;      // from Plot::svg()
  std::string caption;  // what was computed, with which parameters
};
using Block = std::variant<Paragraph, Table, Figure>;

struct Section {
  std::string id;       // HTML id (letters, digits, '-')
  std::string heading;  // <h2>
  std::vector<Block> blocks;
  template <class T>
  Section& add(T b) {
    blocks.emplace_back(std::in_place_type<T>, std::move(b));
    return *this;
  }
};

struct Document {
  std::string title;
  std::vector<std::string> inputs;  // as given (shown in the header)
  std::string tool_version;
  std::vector<Section> sections;
};

std::string renderHtml(const Document& doc);
size_t figureCount(const Document& doc);

}  // namespace tagforge::report
