#include "gnuplot.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace tilth::calibration::report {

namespace fs = std::filesystem;

namespace {
std::string find_program(const std::string& program) {
  if (program.empty()) return "";
  if (program.find('/') != std::string::npos) return ::access(program.c_str(), X_OK) == 0 ? program : "";
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "/usr/bin:/bin");
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    if (dir.empty()) continue;
    const std::string candidate = dir + "/" + program;
    if (::access(candidate.c_str(), X_OK) == 0) return candidate;
  }
  return "";
}

std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\'') out += "'\\''";
    else out += c;
  }
  return out + "'";
}

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}
}  // namespace

Gnuplot::Gnuplot(const std::string& program, const std::string& plots_dir) : plots_dir_(plots_dir) {
  program_path_ = find_program(program);
  if (program.empty())
    reason_ = "plotting was switched off (no gnuplot program given)";
  else if (program_path_.empty())
    reason_ = "gnuplot ('" + program + "') was not found; install it (Debian: gnuplot-nox) and rerun";
}

Plot Gnuplot::draw(const std::string& name, const std::string& title, const std::string& body, int width,
                   int height) const {
  Plot plot;
  plot.name = name;
  plot.title = title;
  if (!available()) {
    plot.missing = reason_;
    return plot;
  }
  const fs::path script = fs::path(plots_dir_) / (name + ".gp");
  const fs::path svg = fs::path(plots_dir_) / (name + ".svg");
  const fs::path err = fs::path(plots_dir_) / (name + ".err");
  {
    std::ofstream out(script);
    // noenhanced: names such as E_c must print as written, not as subscripts.
    out << "set terminal svg size " << width << "," << height << " noenhanced font 'sans,11' background '#ffffff'\n"
        << "set output " << gp_quote(fs::absolute(svg).string()) << "\n"
        << "set title " << gp_quote(title) << "\n"
        << body << "\nunset output\n";
  }
  std::error_code ec;
  fs::remove(svg, ec);
  const std::string cmd = shell_quote(program_path_) + " " + shell_quote(script.string()) + " > /dev/null 2> " +
                          shell_quote(err.string());
  const int status = std::system(cmd.c_str());
  const bool ran = status != -1 && WIFEXITED(status) && WEXITSTATUS(status) == 0;
  if (ran && fs::exists(svg) && fs::file_size(svg, ec) > 0) {
    plot.svg = read_file(svg);
    fs::remove(err, ec);
    return plot;
  }
  std::string why = read_file(err);
  if (why.size() > 300) why = why.substr(0, 300) + "...";
  for (char& c : why)
    if (c == '\n') c = ' ';
  plot.missing = "gnuplot failed on plots/" + name + ".gp" + (why.empty() ? "" : ": " + why);
  return plot;
}

std::string gp_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\'') out += "''";
    else if (c == '\n') out += ' ';
    else out += c;
  }
  return out + "'";
}

std::string gp_tics(const std::vector<std::string>& names) {
  std::string s = "(";
  for (std::size_t i = 0; i < names.size(); ++i) s += (i ? ", " : "") + gp_quote(names[i]) + " " + std::to_string(i);
  return s + ")";
}

std::string gp_num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string gp_datablock(const std::string& name, const std::vector<std::vector<std::string>>& rows) {
  std::string s = "$" + name + " << EOD\n";
  for (const auto& row : rows) {
    for (std::size_t i = 0; i < row.size(); ++i) s += (i ? " " : "") + row[i];
    s += "\n";
  }
  return s + "EOD\n";
}

}  // namespace tilth::calibration::report
