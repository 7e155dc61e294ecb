#pragma once
// A report as a list of blocks (headings, paragraphs, tables, plots, a summary's facts, folded
// details), emitted twice: as Markdown and as self-contained HTML, whose text is the same Markdown
// rendered (markdown_html.hpp). Sections are written once, in terms of blocks. Text in paragraphs,
// cells and headings is Markdown.
#include <string>
#include <vector>

namespace tilth::calibration::report {

struct Plot {
  std::string name;     // file stem under plots/
  std::string title;
  std::string svg;      // drawn SVG text; empty when not drawn
  std::string missing;  // why it was not drawn
};

// One line of a summary: a reader sees label and text; a program reads the exact values from the
// HTML row's data-* attributes (id "<facts id>-<key>"), so a test can hold the page to fit.json.
struct Fact {
  std::string key;    // stable, [a-z0-9_-]
  std::string label;  // Markdown
  std::string text;   // Markdown
  std::vector<std::pair<std::string, std::string>> data;  // data-<name>="<value>"
};

struct Block {
  enum class Kind { heading, paragraph, table, plots, facts, details_begin, details_end } kind = Kind::paragraph;
  int level = 2;
  std::string text;
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::vector<Plot> plots;  // kind plots: more than one = side by side in HTML
  std::vector<Fact> facts;  // kind facts; text = the element id
};

class Document {
 public:
  void heading(int level, const std::string& text);
  void paragraph(const std::string& text);
  void table(std::vector<std::string> header, std::vector<std::vector<std::string>> rows);
  void plots(std::vector<Plot> plots);
  void facts(const std::string& id, std::vector<Fact> facts);
  // What lies between begin_details and end_details is folded in the HTML (<details>), under
  // `summary`; in Markdown it follows a heading of that name at `level`.
  void begin_details(const std::string& summary, int level = 3);
  void end_details();
  const std::vector<Block>& blocks() const { return blocks_; }

  std::string markdown() const;
  std::string html(const std::string& title) const;

 private:
  std::vector<Block> blocks_;
};

std::string html_escape(const std::string& s);
std::string base64(const std::string& bytes);

}  // namespace tilth::calibration::report
