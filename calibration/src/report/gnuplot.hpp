#pragma once
// Draws plots by running gnuplot on a script (svg terminal), one script and one SVG per plot
// under DIR/plots/. When gnuplot is absent every plot comes back "missing" with the reason.
#include <string>
#include <vector>

#include "document.hpp"

namespace tilth::calibration::report {

class Gnuplot {
 public:
  Gnuplot(const std::string& program, const std::string& plots_dir);
  bool available() const { return !program_path_.empty(); }
  const std::string& unavailable_reason() const { return reason_; }
  // `body`: gnuplot commands after the terminal and output are set (data as $blocks).
  Plot draw(const std::string& name, const std::string& title, const std::string& body, int width = 640,
            int height = 420) const;

 private:
  std::string program_path_, plots_dir_, reason_;
};

std::string gp_quote(const std::string& s);  // a single-quoted gnuplot string literal
// A tics list `('a' 0, 'b' 1, ...)`: names[i] labels position i.
std::string gp_tics(const std::vector<std::string>& names);
std::string gp_num(double v);                // round-trip text of a finite double
// A datablock `$name << EOD ... EOD` from rows of already formatted cells.
std::string gp_datablock(const std::string& name, const std::vector<std::vector<std::string>>& rows);

}  // namespace tilth::calibration::report
