#pragma once
// The text layer of `tilth import`: a comma-separated file as rows of cells, each row with the
// line number it came from, so every later message can say "line L, column C". Knows nothing of
// observables or units (csv_import.cpp does).
#include <optional>
#include <string>
#include <vector>

namespace tilth::calibration::csv {

struct Row {
  std::size_t line = 0;            // 1-based line number in the file
  std::vector<std::string> cells;  // trimmed, quotes removed
};

struct Table {
  std::vector<std::string> comments;  // text of the '#' lines before the header, '#' and one space removed
  std::optional<Row> header;          // the first line that is neither blank nor a comment
  std::vector<Row> rows;              // the data rows after it, blank and '#' lines skipped
  std::size_t lines = 0;              // lines in the file
};

// Splits `text` (UTF-8, LF or CRLF, an optional byte-order mark) into a table. Cells are
// separated by commas; a cell in double quotes may hold commas and "" for a quote. Throws
// InputError naming `file`, the line and the column of an unclosed quote or text after one.
Table read_table(const std::string& text, const std::string& file);

// The cell as a finite number ("1.5", "-2e3", "+7"), or nullopt when it is not one.
std::optional<double> parse_number(const std::string& cell);

}  // namespace tilth::calibration::csv
