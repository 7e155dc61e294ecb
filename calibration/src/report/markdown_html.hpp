#pragma once
// Markdown → HTML for the report's text (GitHub-flavoured: bold, code, links, lists, tables) by
// cmark-gfm, the reference CommonMark implementation. Raw HTML in the text is shown as text, never
// passed through: the report's text is data (names, messages), not markup.
#include <string>

namespace tilth::calibration::report {

// Block-level: paragraphs, lists and tables.
std::string markdown_to_html(const std::string& markdown);
// For one line of text inside an element of our own (a table cell, a heading): the same, without
// the paragraph the renderer wraps around a single line.
std::string markdown_inline_html(const std::string& markdown);

}  // namespace tilth::calibration::report
