#include "markdown_html.hpp"

#include <cmark-gfm-core-extensions.h>
#include <cmark-gfm.h>

#include <cctype>
#include <cstdlib>
#include <memory>
#include <mutex>
#include <vector>

namespace tilth::calibration::report {

namespace {
// Raw HTML in the text (an error message's "<number>", a name in angle brackets) shown as the text
// it is: each HTML node becomes a text node of the same characters, which the renderer escapes.
// (The renderer's default would drop it as "raw HTML omitted"; passing it through would let a
// message inject markup.)
void raw_html_as_text(cmark_node* doc) {
  std::vector<cmark_node*> raw;
  cmark_iter* it = cmark_iter_new(doc);
  for (cmark_event_type ev; (ev = cmark_iter_next(it)) != CMARK_EVENT_DONE;) {
    cmark_node* n = cmark_iter_get_node(it);
    const auto type = cmark_node_get_type(n);
    if (ev == CMARK_EVENT_ENTER && (type == CMARK_NODE_HTML_INLINE || type == CMARK_NODE_HTML_BLOCK)) raw.push_back(n);
  }
  cmark_iter_free(it);
  for (cmark_node* n : raw) {
    std::string literal = cmark_node_get_literal(n) ? cmark_node_get_literal(n) : "";
    while (!literal.empty() && literal.back() == '\n') literal.pop_back();
    cmark_node* text = cmark_node_new(CMARK_NODE_TEXT);
    cmark_node_set_literal(text, literal.c_str());
    cmark_node* replacement = text;
    if (cmark_node_get_type(n) == CMARK_NODE_HTML_BLOCK) {
      replacement = cmark_node_new(CMARK_NODE_PARAGRAPH);
      cmark_node_append_child(replacement, text);
    }
    cmark_node_replace(n, replacement);
    cmark_node_free(n);
  }
}
}  // namespace

std::string markdown_to_html(const std::string& markdown) {
  static std::once_flag registered;
  std::call_once(registered, [] { cmark_gfm_core_extensions_ensure_registered(); });
  const std::unique_ptr<cmark_parser, decltype(&cmark_parser_free)> parser(cmark_parser_new(CMARK_OPT_DEFAULT),
                                                                            &cmark_parser_free);
  for (const char* name : {"table", "autolink", "strikethrough"})
    if (cmark_syntax_extension* e = cmark_find_syntax_extension(name)) cmark_parser_attach_syntax_extension(parser.get(), e);
  cmark_parser_feed(parser.get(), markdown.data(), markdown.size());
  const std::unique_ptr<cmark_node, decltype(&cmark_node_free)> doc(cmark_parser_finish(parser.get()), &cmark_node_free);
  raw_html_as_text(doc.get());
  char* html = cmark_render_html(doc.get(), CMARK_OPT_DEFAULT, cmark_parser_get_syntax_extensions(parser.get()));
  std::string out = html ? html : "";
  std::free(html);
  return out;
}

namespace {
// One line as one paragraph: a leading character that would open a block (a list item "-" or
// "1.", a heading "#", a quote ">", a fence, a break "***") is escaped, so a cell holding "-" or
// "1." shows that text.
std::string as_one_paragraph(const std::string& text) {
  std::string line;
  for (char c : text) line += (c == '\n' || c == '\r') ? ' ' : c;
  const auto first = line.find_first_not_of(' ');
  if (first == std::string::npos) return "";
  line.erase(0, first);
  std::size_t digits = 0;
  while (digits < line.size() && digits < 9 && line[digits] >= '0' && line[digits] <= '9') ++digits;
  if (digits > 0 && digits < line.size() && (line[digits] == '.' || line[digits] == ')'))
    return line.substr(0, digits) + "\\" + line.substr(digits);
  const char c0 = line[0];
  const char c1 = line.size() > 1 ? line[1] : ' ';
  const bool thematic_break = line.find_first_not_of(std::string(1, c0) + " ") == std::string::npos && line.size() >= 3;
  const bool marker = (c0 == '-' || c0 == '+' || c0 == '*') && c1 == ' ';
  const bool heading = c0 == '#' && (c1 == ' ' || c1 == '#');
  const bool fence = line.rfind("```", 0) == 0 || line.rfind("~~~", 0) == 0;
  if (marker || heading || fence || c0 == '>' || (line.size() == 1 && std::ispunct(static_cast<unsigned char>(c0))) ||
      (thematic_break && (c0 == '-' || c0 == '*' || c0 == '_')))
    return "\\" + line;
  return line;
}
}  // namespace

std::string markdown_inline_html(const std::string& markdown) {
  std::string html = markdown_to_html(as_one_paragraph(markdown));
  while (!html.empty() && html.back() == '\n') html.pop_back();
  const std::string open = "<p>", close = "</p>";
  // One paragraph and nothing else: its content. Anything else (a list, two paragraphs) stays whole.
  if (html.rfind(open, 0) == 0 && html.size() >= open.size() + close.size() &&
      html.compare(html.size() - close.size(), close.size(), close) == 0 &&
      html.find(open, open.size()) == std::string::npos)
    return html.substr(open.size(), html.size() - open.size() - close.size());
  return html;
}

}  // namespace tilth::calibration::report
