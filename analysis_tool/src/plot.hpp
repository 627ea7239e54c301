#pragma once
// Plots through gnuplot (Debian package gnuplot-nox): each plot is a gnuplot script written next
// to its CSV data, so a person can edit and re-run it, then rendered to PNG.

#include <string>

namespace rths::analysis {

// True when a gnuplot executable is on PATH.
bool gnuplot_available();

// Runs `gnuplot script_name` inside dir. Returns false (and leaves the script) on failure.
bool run_gnuplot(const std::string& dir, const std::string& script_name);

// A gnuplot string literal for text (quotes and backslashes escaped).
std::string gp_quote(const std::string& text);

}  // namespace rths::analysis
