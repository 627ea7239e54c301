#include "plot.hpp"

#include <cstdlib>

namespace rths::analysis {
namespace {

std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += (c == '\'') ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

}  // namespace

bool gnuplot_available() { return std::system("command -v gnuplot >/dev/null 2>&1") == 0; }

bool run_gnuplot(const std::string& dir, const std::string& script_name) {
  const std::string cmd = "cd " + shell_quote(dir) + " && gnuplot " + shell_quote(script_name) + " 2>gnuplot.log";
  const bool ok = std::system(cmd.c_str()) == 0;
  if (ok) std::system(("rm -f " + shell_quote(dir + "/gnuplot.log")).c_str());
  return ok;
}

std::string gp_quote(const std::string& text) {
  std::string out = "\"";
  for (char c : text) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

}  // namespace rths::analysis
