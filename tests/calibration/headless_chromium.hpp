#pragma once
// A page as a browser shows it: headless Chromium (Debian package chromium, scripts/setup.sh)
// loads an HTML file, prints the DOM it built, and logs every console message to stderr, where
// "CONSOLE" marks them. Reports carry no script, so any console message is an error (an uncaught
// exception, a resource that failed to load).
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "scratch_dir.hpp"

namespace headless {

namespace fs = std::filesystem;

struct Page {
  int status = -1;                    // chromium's exit status
  std::string dom;                    // the serialised DOM after load
  std::vector<std::string> console;   // the console messages logged
  std::string log;                    // all of stderr, for a failure message
};

inline std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

inline Page load(const fs::path& html) {
  const fs::path work = tilth::testing_support::scratch_dir("chromium_" + html.parent_path().filename().string());
  const fs::path dom = work / "dom.html", err = work / "stderr.txt";
  // A profile of its own (no state from another run); --no-sandbox: tests run as root in CI.
  // timeout: a browser that hangs fails the test instead of stopping the suite.
  const std::string cmd = "timeout 120 chromium --headless --disable-gpu --no-sandbox --no-first-run "
                          "--user-data-dir='" + (work / "profile").string() + "' --enable-logging=stderr --v=0 "
                          "--dump-dom 'file://" + fs::absolute(html).string() + "' > '" + dom.string() + "' 2> '" +
                          err.string() + "'";
  Page page;
  const int raw = std::system(cmd.c_str());
  page.status = raw != -1 && WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  page.dom = slurp(dom);
  page.log = slurp(err);
  std::stringstream lines(page.log);
  for (std::string line; std::getline(lines, line);)
    if (line.find(":CONSOLE") != std::string::npos) page.console.push_back(line);
  return page;
}

// The element with id `id`'s data-* attributes as the browser parsed them (name without "data-").
// Plain string search: std::regex recurses per character and overflows the stack on a page of
// embedded plots.
inline std::map<std::string, std::string> data_attributes(const std::string& dom, const std::string& id) {
  std::map<std::string, std::string> out;
  const auto at = dom.find(" id=\"" + id + "\"");
  if (at == std::string::npos) return out;
  const std::string tag = dom.substr(at, dom.find('>', at) - at);
  for (auto p = tag.find(" data-"); p != std::string::npos; p = tag.find(" data-", p + 1)) {
    const auto eq = tag.find("=\"", p), close = tag.find('"', eq + 2);
    if (eq == std::string::npos || close == std::string::npos) break;
    out[tag.substr(p + 6, eq - p - 6)] = tag.substr(eq + 2, close - eq - 2);
  }
  return out;
}

// The text of the element with id `id` as a reader sees it: its markup up to the closing tag, tags
// removed, the entities the serialiser writes (&lt; &gt; &amp;) decoded.
inline std::string text_of(const std::string& dom, const std::string& id, const std::string& tag = "tr") {
  const auto at = dom.find(" id=\"" + id + "\"");
  if (at == std::string::npos) return "";
  const auto start = dom.find('>', at), end = dom.find("</" + tag + ">", at);
  const std::string inner = dom.substr(start + 1, end - start - 1);
  std::string text;
  bool in_tag = false;
  for (char c : inner) {
    if (c == '<') in_tag = true;
    else if (c == '>') in_tag = false;
    else if (!in_tag) text += c;
  }
  for (const auto& [entity, c] : {std::pair{"&lt;", "<"}, std::pair{"&gt;", ">"}, std::pair{"&amp;", "&"}})
    for (auto p = text.find(entity); p != std::string::npos; p = text.find(entity, p + 1)) text.replace(p, std::string(entity).size(), c);
  return text;
}

}  // namespace headless
