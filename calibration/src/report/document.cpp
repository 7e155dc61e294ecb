#include "document.hpp"

#include <cctype>

#include "markdown_html.hpp"

namespace tilth::calibration::report {

void Document::heading(int level, const std::string& text) {
  Block b;
  b.kind = Block::Kind::heading;
  b.level = level;
  b.text = text;
  blocks_.push_back(std::move(b));
}

void Document::paragraph(const std::string& text) {
  Block b;
  b.kind = Block::Kind::paragraph;
  b.text = text;
  blocks_.push_back(std::move(b));
}

void Document::table(std::vector<std::string> header, std::vector<std::vector<std::string>> rows) {
  Block b;
  b.kind = Block::Kind::table;
  b.header = std::move(header);
  b.rows = std::move(rows);
  blocks_.push_back(std::move(b));
}

void Document::plots(std::vector<Plot> plots) {
  if (plots.empty()) return;
  Block b;
  b.kind = Block::Kind::plots;
  b.plots = std::move(plots);
  blocks_.push_back(std::move(b));
}

void Document::facts(const std::string& id, std::vector<Fact> facts) {
  if (facts.empty()) return;
  Block b;
  b.kind = Block::Kind::facts;
  b.text = id;
  b.facts = std::move(facts);
  blocks_.push_back(std::move(b));
}

void Document::begin_details(const std::string& summary, int level) {
  Block b;
  b.kind = Block::Kind::details_begin;
  b.level = level;
  b.text = summary;
  blocks_.push_back(std::move(b));
}

void Document::end_details() {
  Block b;
  b.kind = Block::Kind::details_end;
  blocks_.push_back(std::move(b));
}

namespace {
std::string md_cell(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '|') out += "\\|";
    else if (c == '\n') out += ' ';
    else out += c;
  }
  return out;
}
}  // namespace

std::string Document::markdown() const {
  std::string md;
  for (const auto& b : blocks_) {
    switch (b.kind) {
      case Block::Kind::heading:
        md += std::string(static_cast<std::size_t>(b.level), '#') + " " + b.text + "\n\n";
        break;
      case Block::Kind::paragraph:
        md += b.text + "\n\n";
        break;
      case Block::Kind::table: {
        md += "|";
        for (const auto& h : b.header) md.append(" ").append(md_cell(h)).append(" |");
        md += "\n|";
        for (std::size_t i = 0; i < b.header.size(); ++i) md += "---|";
        md += "\n";
        for (const auto& row : b.rows) {
          md += "|";
          for (std::size_t i = 0; i < b.header.size(); ++i)
            md.append(" ").append(md_cell(i < row.size() ? row[i] : "")).append(" |");
          md += "\n";
        }
        md += "\n";
        break;
      }
      case Block::Kind::plots:
        for (const auto& p : b.plots) {
          if (!p.svg.empty())
            md += "![" + p.title + "](plots/" + p.name + ".svg)\n\n";
          else
            md += "*Plot \"" + p.title + "\" is missing: " + p.missing + "*\n\n";
        }
        break;
      case Block::Kind::facts:
        md += "| | |\n|---|---|\n";
        for (const auto& f : b.facts) md += "| " + md_cell(f.label) + " | " + md_cell(f.text) + " |\n";
        md += "\n";
        break;
      case Block::Kind::details_begin:
        md += std::string(static_cast<std::size_t>(b.level), '#') + " " + b.text + "\n\n";
        break;
      case Block::Kind::details_end:
        break;
    }
  }
  return md;
}

std::string html_escape(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string base64(const std::string& bytes) {
  static const char* alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const unsigned v = (static_cast<unsigned char>(bytes[i]) << 16) | (static_cast<unsigned char>(bytes[i + 1]) << 8) |
                       static_cast<unsigned char>(bytes[i + 2]);
    out += alphabet[(v >> 18) & 63];
    out += alphabet[(v >> 12) & 63];
    out += alphabet[(v >> 6) & 63];
    out += alphabet[v & 63];
  }
  if (i + 1 == bytes.size()) {
    const unsigned v = static_cast<unsigned char>(bytes[i]) << 16;
    out += alphabet[(v >> 18) & 63];
    out += alphabet[(v >> 12) & 63];
    out += "==";
  } else if (i + 2 == bytes.size()) {
    const unsigned v = (static_cast<unsigned char>(bytes[i]) << 16) | (static_cast<unsigned char>(bytes[i + 1]) << 8);
    out += alphabet[(v >> 18) & 63];
    out += alphabet[(v >> 12) & 63];
    out += alphabet[(v >> 6) & 63];
    out += '=';
  }
  return out;
}

namespace {
// Numbers line up on the right, words read from the left: a cell that starts like a number (a
// digit, a sign, an interval's "[", "<", "±", "—") is numeric.
bool looks_numeric(const std::string& s) {
  if (s.empty()) return true;
  const unsigned char c = static_cast<unsigned char>(s[0]);
  if (std::isdigit(c) || c == '-' || c == '+' || c == '[' || c == '<' || c == '.') return true;
  for (const char* prefix : {"±", "—", "−"})
    if (s.rfind(prefix, 0) == 0) return true;
  return false;
}
}  // namespace

std::string Document::html(const std::string& title) const {
  static const std::string empty;
  std::string h =
      "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>" + html_escape(title) +
      "</title>\n<style>\n"
      "body{font-family:sans-serif;max-width:1200px;margin:2em auto;padding:0 1em;color:#222;line-height:1.4}\n"
      ".table{overflow-x:auto}\n"
      "table{border-collapse:collapse;margin:1em 0;font-size:90%}\n"
      "th,td{border:1px solid #bbb;padding:3px 8px;text-align:right;vertical-align:top}\n"
      "th{background:#eee}td:first-child,th:first-child,td.t,th.t{text-align:left}\n"
      "table.summary{font-size:100%;border:2px solid #557}\n"
      "table.summary th{text-align:left;background:#eef;white-space:nowrap}table.summary td{text-align:left}\n"
      "code{background:#f3f3f3;padding:0 3px;border-radius:3px}\n"
      "details{margin:1em 0;padding:0.3em 0.8em;border:1px solid #ccc;border-radius:4px}\n"
      "summary{cursor:pointer;font-weight:bold}\n"
      ".plots{display:flex;flex-wrap:wrap;gap:1em}.plots figure{margin:0}.plots img{max-width:100%}\n"
      "figcaption{font-size:85%;color:#555}.missing{color:#a00;font-style:italic}\n"
      "</style>\n</head>\n<body>\n";
  for (const auto& b : blocks_) {
    switch (b.kind) {
      case Block::Kind::heading: {
        const std::string tag = std::string("h") + std::to_string(b.level);
        h += "<" + tag + ">" + markdown_inline_html(b.text) + "</" + tag + ">\n";
        break;
      }
      case Block::Kind::paragraph:
        h += markdown_to_html(b.text);
        break;
      case Block::Kind::table:
        h += "<div class=\"table\"><table>\n<tr>";
        for (std::size_t i = 0; i < b.header.size(); ++i) {
          // A header sits over its column as the column's first cell does.
          const bool text = i > 0 && !b.rows.empty() && b.rows[0].size() > i && !looks_numeric(b.rows[0][i]);
          h += (text ? "<th class=\"t\">" : "<th>") + markdown_inline_html(b.header[i]) + "</th>";
        }
        h += "</tr>\n";
        for (const auto& row : b.rows) {
          h += "<tr>";
          for (std::size_t i = 0; i < b.header.size(); ++i) {
            const std::string& cell = i < row.size() ? row[i] : empty;
            h += (i > 0 && !looks_numeric(cell) ? "<td class=\"t\">" : "<td>") + markdown_inline_html(cell) + "</td>";
          }
          h += "</tr>\n";
        }
        h += "</table></div>\n";
        break;
      case Block::Kind::plots:
        h += "<div class=\"plots\">\n";
        for (const auto& p : b.plots) {
          if (!p.svg.empty())
            h += "<figure><img alt=\"" + html_escape(p.title) + "\" src=\"data:image/svg+xml;base64," + base64(p.svg) +
                 "\"><figcaption>" + html_escape(p.title) + "</figcaption></figure>\n";
          else
            h += "<p class=\"missing\">Plot \"" + html_escape(p.title) + "\" is missing: " + html_escape(p.missing) + "</p>\n";
        }
        h += "</div>\n";
        break;
      case Block::Kind::facts:
        h += "<table class=\"summary\" id=\"" + html_escape(b.text) + "\">\n";
        for (const auto& f : b.facts) {
          h += "<tr id=\"" + html_escape(b.text + "-" + f.key) + "\" data-key=\"" + html_escape(f.key) + "\"";
          for (const auto& [name, value] : f.data) h += " data-" + html_escape(name) + "=\"" + html_escape(value) + "\"";
          h += "><th>" + markdown_inline_html(f.label) + "</th><td>" + markdown_inline_html(f.text) + "</td></tr>\n";
        }
        h += "</table>\n";
        break;
      case Block::Kind::details_begin:
        h += "<details>\n<summary>" + markdown_inline_html(b.text) + "</summary>\n";
        break;
      case Block::Kind::details_end:
        h += "</details>\n";
        break;
    }
  }
  h += "</body>\n</html>\n";
  return h;
}

}  // namespace tilth::calibration::report
