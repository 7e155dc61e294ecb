#pragma once
// A report as a list of blocks (headings, paragraphs, tables, plots), emitted twice: as Markdown
// and as self-contained HTML. Sections are written once, in terms of blocks.
#include <string>
#include <vector>

namespace tilth::calibration::report {

struct Plot {
  std::string name;     // file stem under plots/
  std::string title;
  std::string svg;      // drawn SVG text; empty when not drawn
  std::string missing;  // why it was not drawn
};

struct Block {
  enum class Kind { heading, paragraph, table, plots } kind = Kind::paragraph;
  int level = 2;
  std::string text;
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::vector<Plot> plots;  // kind plots: more than one = side by side in HTML
};

class Document {
 public:
  void heading(int level, const std::string& text);
  void paragraph(const std::string& text);
  void table(std::vector<std::string> header, std::vector<std::vector<std::string>> rows);
  void plots(std::vector<Plot> plots);
  const std::vector<Block>& blocks() const { return blocks_; }

  std::string markdown() const;
  std::string html(const std::string& title) const;

 private:
  std::vector<Block> blocks_;
};

std::string html_escape(const std::string& s);
std::string base64(const std::string& bytes);

}  // namespace tilth::calibration::report
