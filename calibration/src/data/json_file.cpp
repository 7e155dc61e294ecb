// Reading JSON files with messages that name the file. Bare NaN / Infinity tokens (which some
// writers emit but JSON forbids) are turned into marker strings first, so the validators can say
// WHICH field holds the NaN instead of failing with a bare parse error.
#include <cctype>
#include <fstream>
#include <sstream>

#include "tilth/calibration/data/dataset.hpp"

namespace tilth::calibration {

namespace {
std::string mark_non_finite_tokens(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  bool in_string = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      out += c;
      if (c == '\\' && i + 1 < text.size()) out += text[++i];
      else if (c == '"') in_string = false;
      continue;
    }
    if (c == '"') {
      in_string = true;
      out += c;
      continue;
    }
    const auto starts = [&](const char* tok) { return text.compare(i, std::char_traits<char>::length(tok), tok) == 0; };
    const auto boundary = [&](std::size_t j) { return j >= text.size() || !std::isalnum(static_cast<unsigned char>(text[j])); };
    if (starts("-Infinity") && boundary(i + 9)) { out += "\"-Infinity\""; i += 8; continue; }
    if (starts("Infinity") && boundary(i + 8)) { out += "\"Infinity\""; i += 7; continue; }
    if (starts("-NaN") && boundary(i + 4)) { out += "\"NaN\""; i += 3; continue; }
    if ((starts("NaN") || starts("nan")) && boundary(i + 3) && (i == 0 || !std::isalnum(static_cast<unsigned char>(text[i - 1])))) {
      out += "\"NaN\"";
      i += 2;
      continue;
    }
    out += c;
  }
  return out;
}
}  // namespace

nlohmann::json read_json_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError({{path, "", "cannot open the file"}});
  std::stringstream ss;
  ss << in.rdbuf();
  try {
    return nlohmann::json::parse(mark_non_finite_tokens(ss.str()));
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError({{path, "", std::string("not valid JSON: ") + e.what()}});
  }
}

}  // namespace tilth::calibration
