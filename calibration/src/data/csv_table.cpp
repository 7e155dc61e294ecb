#include "csv_table.hpp"

#include <charconv>
#include <cmath>

#include "tilth/calibration/data/faults.hpp"

namespace tilth::calibration::csv {

namespace {

std::string trim(const std::string& s) {
  const auto first = s.find_first_not_of(" \t");
  if (first == std::string::npos) return "";
  const auto last = s.find_last_not_of(" \t");
  return s.substr(first, last - first + 1);
}

[[noreturn]] void fail(const std::string& file, std::size_t line, std::size_t column, const std::string& what) {
  throw InputError({{file, "line " + std::to_string(line) + ", column " + std::to_string(column), what}});
}

std::vector<std::string> split_cells(const std::string& line, const std::string& file, std::size_t line_no) {
  std::vector<std::string> cells;
  std::size_t i = 0;
  while (true) {
    const std::size_t column = cells.size() + 1;
    std::string cell;
    const auto start = line.find_first_not_of(" \t", i);
    if (start != std::string::npos && line[start] == '"') {
      std::size_t k = start + 1;
      bool closed = false;
      while (k < line.size()) {
        if (line[k] == '"') {
          if (k + 1 < line.size() && line[k + 1] == '"') {
            cell += '"';
            k += 2;
            continue;
          }
          closed = true;
          ++k;
          break;
        }
        cell += line[k++];
      }
      if (!closed) fail(file, line_no, column, "unclosed quote; a quoted cell ends with \" on the same line");
      const auto comma = line.find(',', k);
      if (!trim(line.substr(k, comma == std::string::npos ? std::string::npos : comma - k)).empty())
        fail(file, line_no, column, "text after the closing quote; expected a comma or the end of the line");
      cells.push_back(cell);  // quoted: kept as written
      if (comma == std::string::npos) break;
      i = comma + 1;
      continue;
    }
    const auto comma = line.find(',', i);
    cells.push_back(trim(line.substr(i, comma == std::string::npos ? std::string::npos : comma - i)));
    if (comma == std::string::npos) break;
    i = comma + 1;
  }
  return cells;
}

}  // namespace

Table read_table(const std::string& text, const std::string& file) {
  Table t;
  std::size_t pos = 0;
  // A spreadsheet's UTF-8 export often starts with a byte-order mark; it is not part of the header.
  if (text.rfind("\xEF\xBB\xBF", 0) == 0) pos = 3;
  while (pos < text.size()) {
    auto end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    std::string line = text.substr(pos, end - pos);
    pos = end + 1;
    ++t.lines;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const std::string bare = trim(line);
    if (bare.empty()) continue;
    if (bare.front() == '#') {
      if (!t.header) t.comments.push_back(trim(bare.substr(1)));
      continue;
    }
    Row r{t.lines, split_cells(line, file, t.lines)};
    if (!t.header) t.header = std::move(r);
    else t.rows.push_back(std::move(r));
  }
  return t;
}

std::optional<double> parse_number(const std::string& cell) {
  std::string s = cell;
  // from_chars takes a leading '-' but not '+'; "+-1" is not a number either.
  if (!s.empty() && s.front() == '+') {
    s.erase(0, 1);
    if (!s.empty() && (s.front() == '+' || s.front() == '-')) return std::nullopt;
  }
  if (s.empty()) return std::nullopt;
  double v = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || end != s.data() + s.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

}  // namespace tilth::calibration::csv
