#include "run_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <sstream>

#include "limit_file.hpp"
#include "plot.hpp"

namespace rths::sim {
namespace {

using analysis::gp_number;
using analysis::gp_quote;

constexpr std::size_t kMaxRows = 8192;
constexpr std::size_t kMaxSpectrumRows = 4096;
constexpr double kSpectrumTopHz = 50.0;  // the spectra plot's range: RTHS structures' modes lie below

std::string html_escape(const std::string& s) {
  std::string out;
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

// A value (or a list, one per actuator) with its unit; a dash where there is none.
std::string cell(const nlohmann::json& v, double scale, int digits, const std::string& unit) {
  if (v.is_null()) return "&ndash;";
  if (v.is_array()) {
    std::string s;
    for (const auto& x : v) {
      if (!s.empty()) s += ", ";
      s += cell(x, scale, digits, unit);
    }
    return s;
  }
  return gp_number(v.get<double>() * scale, digits) + unit;
}

// "none", "poly:1, compensating 8 ms", "adaptive (estimate-driven, order 2)".
std::string compensation_text(const nlohmann::json& c) {
  const std::string mode = c.value("mode", std::string("none"));
  if (mode == "polynomial" || mode == "poly")
    return "poly:" + std::to_string(c.value("order", 0)) + ", compensating " + gp_number(c.value("compensated_delay_s", 0.0) * 1e3, 4) + " ms";
  if (mode == "adaptive") return "adaptive (from the delay estimate), order " + std::to_string(c.value("order", 0));
  return mode;
}

// The event lines every time plot carries: the trip and the divergence, red, labelled.
// False for a floor the record has no sample of (a physical floor of a CAN log's replay).
bool floor_recorded(const RunRecord& run, std::size_t f) {
  return std::any_of(run.floors_m[f].begin(), run.floors_m[f].end(), [](double x) { return !std::isnan(x); });
}

std::string event_marks(const RunRecord& run) {
  std::string s;
  int n = 1;
  const auto mark = [&](double t, const std::string& text) {
    const std::string x = gp_number(t, 10), id = std::to_string(n++);
    s += "set arrow " + id + " from " + x + ", graph 0 to " + x + ", graph 1 nohead lw 2 lc 'red' front\n";
    s += "set label " + id + " " + gp_quote(text) + " at " + x + ", graph 0.95 left offset 0.5,0 tc 'red' front\n";
  };
  if (run.trip_time_s) mark(*run.trip_time_s, "TRIPPED (" + run.trip_reason + ") at " + gp_number(*run.trip_time_s, 4) + " s");
  if (run.divergence_time_s) mark(*run.divergence_time_s, "diverged at " + gp_number(*run.divergence_time_s, 4) + " s");
  return s;
}

std::string svg_body(const std::string& svg) {
  const std::size_t at = svg.find("<svg");
  return at == std::string::npos ? std::string() : svg.substr(at);
}

}  // namespace

analysis::OutputFiles run_report(const RunRecord& run, const Evaluation& e, const ReportContext& c, std::string& problems) {
  analysis::OutputFiles files;
  const std::size_t n = run.time_s.size(), R = run.actuators.size(), F = run.floors_m.size();
  const std::size_t stride = std::max<std::size_t>(1, (n + kMaxRows - 1) / kMaxRows);
  const double end_s = run.time_s.back();
  // After a trip or a divergence the time plots end 2 s later: the actuator ramping home over the
  // rest of the record would squeeze the test into a sliver.
  const std::optional<double> event = first_event_s(run);
  const double plot_end_s = event ? std::min(end_s, *event + 2.0) : end_s;
  // Fixed margins: the panels of a figure, and the figures of the page, line up whatever their
  // keys' widths.
  const std::string xrange = "set lmargin at screen 0.09\nset rmargin at screen 0.72\nset xrange [" + gp_number(run.time_s.front(), 8) + ":" +
                             gp_number(plot_end_s, 8) + "]\n";
  const std::string common = "set datafile separator ','\nset grid\nset key outside right top\n";
  std::vector<std::string> scripts;
  const auto add_plot = [&](const std::string& stem, int w, int h, const std::string& body) {
    files.emplace_back(stem + ".gp", analysis::gp_png_and_svg(stem, w, h, 11, common + body));
    scripts.push_back(stem + ".gp");
  };

  // The controller's energy indicator, where the run recorded it (rig and bus mode).
  const bool energy = R > 0 && run.energy_injected_J.size() == n && run.energy_window_ratio.size() == n;
  // Data, decimated for the figures.
  {
    std::ostringstream t, fl;
    t.precision(9);
    fl.precision(9);
    t << "time_s";
    for (std::size_t j = 1; j <= R; ++j)
      t << ",target" << j << "_m,command" << j << "_m,measured" << j << "_m,delay_estimate" << j << "_s,tracking_indicator" << j << "_m2";
    if (energy) t << ",energy_injected_J,energy_window_ratio";
    t << '\n';
    fl << "time_s";
    for (std::size_t f = 1; f <= F; ++f) fl << ",x" << f << "_m,reference_x" << f << "_m";
    fl << '\n';
    for (std::size_t k = 0; k < n; k += stride) {
      t << run.time_s[k];
      for (std::size_t j = 0; j < R; ++j) {
        const RunRecord::Actuator& a = run.actuators[j];
        t << ',' << a.target_m[k] << ',' << a.command_m[k] << ',' << a.measured_m[k] << ',';
        if (k < a.delay_estimate_s.size()) t << a.delay_estimate_s[k];
        t << ',' << e.actuators[j].tracking_indicator_m2[k];
      }
      if (energy) {
        t << ',' << run.energy_injected_J[k] << ',';
        if (!std::isnan(run.energy_window_ratio[k])) t << run.energy_window_ratio[k];
      }
      t << '\n';
      fl << run.time_s[k];
      for (std::size_t f = 0; f < F; ++f) {
        fl << ',' << run.floors_m[f][k] << ',';
        if (!std::isnan(run.reference_m[f][k])) fl << run.reference_m[f][k];
      }
      fl << '\n';
    }
    if (R > 0) files.emplace_back("report_time.csv", t.str());
    files.emplace_back("report_floors.csv", fl.str());
    std::ostringstream sp;
    sp.precision(9);
    sp << "omega_rad_s,interface_amplitude_m,ground_amplitude_mps2\n";
    // The ground's spectrum over the span of the interface's (up to the first event).
    const std::size_t span = event ? std::max<std::size_t>(16, static_cast<std::size_t>(std::upper_bound(run.time_s.begin(), run.time_s.end(), *event) -
                                                                                       run.time_s.begin()))
                                   : n;
    const Spectrum ground = run.ground_accel_mps2.size() == n
                                ? amplitude_spectrum(run.ground_accel_mps2.data(), std::min(span, n), run.time_s[1] - run.time_s[0])
                                : Spectrum{};
    // Up to the plot's 50 Hz, at most kMaxSpectrumRows rows: each the largest of its group of
    // bins, so that no peak is lost (a 10-minute run has a million bins).
    const std::vector<double>& w = e.interface_spectrum.omega_rad_s;
    std::size_t bins = 0;
    while (bins < w.size() && w[bins] <= 2 * std::numbers::pi * kSpectrumTopHz) ++bins;
    const std::size_t group = std::max<std::size_t>(1, (bins + kMaxSpectrumRows - 1) / kMaxSpectrumRows);
    for (std::size_t m0 = 0; m0 < bins; m0 += group) {
      std::size_t top = m0;
      double g = 0.0;
      for (std::size_t m = m0; m < std::min(bins, m0 + group); ++m) {
        if (e.interface_spectrum.amplitude[m] > e.interface_spectrum.amplitude[top]) top = m;
        if (m < ground.amplitude.size()) g = std::max(g, ground.amplitude[m]);
      }
      sp << w[top] << ',' << e.interface_spectrum.amplitude[top] << ',';
      if (m0 < ground.amplitude.size()) sp << g;
      sp << '\n';
    }
    files.emplace_back("report_spectrum.csv", sp.str());
  }

  const std::string marks = event_marks(run);
  if (R > 0) {
    std::string b = xrange + marks + "set multiplot layout " + std::to_string(R) + ",1 title 'target, command and measured interface displacement'\n";
    for (std::size_t j = 0; j < R; ++j) {
      const std::size_t col = 2 + 5 * j;
      b += "set ylabel " + gp_quote("actuator " + std::to_string(j + 1) + " [m]") + "\n" + (j + 1 == R ? "set xlabel 'time [s]'\n" : "") +
           "plot 'report_time.csv' skip 1 using 1:" + std::to_string(col) + " with lines lw 1.2 lc 'black' title 'target x_t (numerical)', "
           "'' skip 1 using 1:" + std::to_string(col + 1) + " with lines dt 2 lw 1.5 lc 'blue' title 'command x_c', "
           "'' skip 1 using 1:" + std::to_string(col + 2) + " with lines lw 1.5 lc 'red' title 'measured x_m'\n";
    }
    add_plot("time_history", 1100, 300 + 250 * static_cast<int>(R), b + "unset multiplot\n");

    std::string s = "set multiplot layout 1," + std::to_string(R) + " title 'synchronisation subspace: measured against command'\n"
                    "set size ratio -1\nset key bottom right\n";
    for (std::size_t j = 0; j < R; ++j) {
      const std::size_t col = 2 + 5 * j;
      s += "set xlabel " + gp_quote("command x_c" + std::to_string(j + 1) + " [m]") + "\nset ylabel " +
           gp_quote("measured x_m" + std::to_string(j + 1) + " [m]") + "\nplot 'report_time.csv' skip 1 using " + std::to_string(col + 1) +
           ":" + std::to_string(col + 2) + " with lines lw 1 lc 'red' title 'x_m against x_c', x with lines lc 'black' dt 2 title 'x_m = x_c'\n";
    }
    add_plot("synchronisation", 520 * static_cast<int>(R) + 200, 560, s + "unset multiplot\n");

    std::string d = xrange + marks + "set xlabel 'time [s]'\nset ylabel 'delay [ms]'\nset title 'the controller''s actuator delay estimate against the limit'\nplot ";
    for (std::size_t j = 0; j < R; ++j)
      d += (j ? ", " : "") + std::string("'report_time.csv' skip 1 using 1:($") + std::to_string(5 + 5 * j) + "*1000) with lines lw 1.5 lc " +
           std::to_string(j + 1) + " title " + gp_quote("estimate, actuator " + std::to_string(j + 1));
    if (c.limit != nullptr) {
      const limit::LimitArtifact& a = *c.limit;
      for (int i = 0; i < a.interval_count; ++i) {
        const limit::DelayInterval& v = a.stable_intervals[static_cast<std::size_t>(i)];
        d += ", " + gp_number((v.hi_s - a.margin_s) * 1e3, 8) + " with lines lw 2 dt 2 lc 'red' title " +
             gp_quote("trip above " + gp_number((v.hi_s - a.margin_s) * 1e3, 4) + " ms (stable to " + gp_number(v.hi_s * 1e3, 4) + " ms, margin)");
        if (v.lo_s > 0.0)
          d += ", " + gp_number((v.lo_s + a.margin_s) * 1e3, 8) + " with lines lw 2 dt 3 lc 'red' title " +
               gp_quote("trip below " + gp_number((v.lo_s + a.margin_s) * 1e3, 4) + " ms");
      }
    }
    add_plot("delay_estimates", 1100, 450, d + "\n");

    std::string ti = xrange + marks + "set xlabel 'time [s]'\nset ylabel 'TI [m^2]'\nset title 'tracking indicator (positive: x_m lags x_c)'\nplot ";
    for (std::size_t j = 0; j < R; ++j)
      ti += (j ? ", " : "") + std::string("'report_time.csv' skip 1 using 1:") + std::to_string(6 + 5 * j) + " with lines lw 1.5 lc " +
            std::to_string(j + 1) + " title " + gp_quote("actuator " + std::to_string(j + 1));
    add_plot("tracking_indicator", 1100, 400, ti + "\n");

    if (energy) {
      const std::string col = std::to_string(2 + 5 * R);
      std::string en = xrange + marks + "set multiplot layout 2,1 title " +
                       gp_quote("the controller's energy indicator in the band of omega_cr (zero with the interlock off)") + "\n";
      en += "set ylabel 'injected since start [J]'\nplot 'report_time.csv' skip 1 using 1:" + col +
            " with lines lw 1.5 lc 'dark-violet' title 'energy the interface injected'\n";
      en += "unset label\nset xlabel 'time [s]'\nset ylabel 'injected / dissipated'\nset offsets 0, 0, graph 0.1, graph 0.1\nplot 'report_time.csv' skip 1 using 1:" +
            std::to_string(3 + 5 * R) + " with steps lw 1.5 lc 'dark-violet' title 'each window', 1 with lines dt 2 lw 2 lc 'red' "
            "title 'the stability edge (ratio 1, the default limit)'\nunset multiplot\n";
      add_plot("energy_indicator", 1100, 600, en);
    }
  }

  {
    std::string b = xrange + marks + "set xlabel 'time [s]'\nset ylabel 'floor displacement [m]'\nset title 'every floor against the reference (dashed: the same excitation without delay)'\nplot ";
    for (std::size_t f = 0; f < F; ++f) {
      const std::string name = "floor " + std::to_string(f + 1);
      if (floor_recorded(run, f))
        b += (f ? ", " : "") + std::string("'report_floors.csv' skip 1 using 1:") + std::to_string(2 + 2 * f) + " with lines lw 1.5 lc " +
             std::to_string(f + 1) + " title " + gp_quote(name) + ", ''";
      else
        b += (f ? ", " : "") + std::string("'report_floors.csv'");
      b += " skip 1 using 1:" + std::to_string(3 + 2 * f) + " with lines dt 2 lc " + std::to_string(f + 1) + " title " +
           gp_quote(name + ", reference" + (floor_recorded(run, f) ? "" : " (the run's: not recorded)"));
    }
    add_plot("floors", 1100, 450, b + "\n");
  }
  {
    const double top_hz =
        std::min(kSpectrumTopHz, e.interface_spectrum.omega_rad_s.empty() ? kSpectrumTopHz : e.interface_spectrum.omega_rad_s.back() / (2 * std::numbers::pi));
    std::string b = "set lmargin at screen 0.09\nset rmargin at screen 0.72\nset xrange [0:" + gp_number(top_hz, 6) +
                    "]\nset multiplot layout 2,1 title 'amplitude spectra (Hann window)'\n";
    b += "set ylabel 'interface displacement [m]'\n";
    const double wd = e.dominant_frequency_rad_s / (2 * std::numbers::pi);
    b += "set arrow 1 from " + gp_number(wd, 8) + ", graph 0 to " + gp_number(wd, 8) + ", graph 1 nohead lc 'blue' dt 2\n";
    b += "set label 1 " + gp_quote("dominant " + gp_number(e.dominant_frequency_rad_s, 4) + " rad/s") + " at " + gp_number(wd, 8) +
         ", graph 0.9 left offset 0.5,0 tc 'blue'\n";
    if (e.omega_cr_rad_s) {
      const double wc = *e.omega_cr_rad_s / (2 * std::numbers::pi);
      b += "set arrow 2 from " + gp_number(wc, 8) + ", graph 0 to " + gp_number(wc, 8) + ", graph 1 nohead lc 'red' lw 2\n";
      b += "set label 2 " + gp_quote("omega_cr " + gp_number(*e.omega_cr_rad_s, 4) + " rad/s (the limit)") + " at " + gp_number(wc, 8) +
           ", graph 0.75 left offset 0.5,0 tc 'red'\n";
    }
    if (e.growth_frequency_rad_s) {
      const double wg = *e.growth_frequency_rad_s / (2 * std::numbers::pi);
      b += "set arrow 3 from " + gp_number(wg, 8) + ", graph 0 to " + gp_number(wg, 8) + ", graph 1 nohead lc 'orange' lw 2\n";
      b += "set label 3 " + gp_quote("growth " + gp_number(*e.growth_frequency_rad_s, 4) + " rad/s") + " at " + gp_number(wg, 8) +
           ", graph 0.6 left offset 0.5,0 tc 'orange'\n";
    }
    b += "plot 'report_spectrum.csv' skip 1 using ($1/(2*pi)):2 with lines lw 1.5 lc 'black' notitle\n";
    b += "unset arrow\nunset label\nset xlabel 'frequency [Hz]'\nset ylabel 'ground acceleration [m/s^2]'\n"
         "plot 'report_spectrum.csv' skip 1 using ($1/(2*pi)):3 with lines lw 1.5 lc 'dark-green' notitle\nunset multiplot\n";
    add_plot("spectra", 1100, 650, b);
  }

  problems = analysis::render_into(files, scripts);

  // report.html: everything inline.
  const nlohmann::json& j = c.evaluation;
  const nlohmann::json& m = j["metrics"];
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>RTHS test report: " << html_escape(c.model->name)
    << "</title>\n<style>body{font-family:sans-serif;font-size:15px;margin:24px;max-width:1200px;color:#111}"
       "table{border-collapse:collapse;margin:8px 0 18px}td,th{border:1px solid #999;padding:4px 10px;text-align:left}"
       "th{background:#eee}h1{font-size:24px}h2{font-size:19px;margin-top:28px}.bad{color:#b00;font-weight:bold}"
       "figure{margin:10px 0 24px}figcaption{font-size:14px;color:#333}svg{max-width:100%;height:auto}</style></head><body>\n";
  h << "<h1>RTHS test report: " << html_escape(c.model->name) << "</h1>\n<table>\n";
  const auto row = [&](const std::string& k, const std::string& v) { h << "<tr><th>" << k << "</th><td>" << v << "</td></tr>\n"; };
  row("model", html_escape(c.model->source) + " (" + std::to_string(c.model->stories.size()) + " stories, model_sha256 " +
               html_escape(j.value("model_sha256", std::string())) + ")");
  row("run", html_escape(c.run_path) + ": " + std::to_string(n) + " samples at " + gp_number((run.time_s[1] - run.time_s[0]) * 1e3, 6) +
             " ms over " + gp_number(end_s - run.time_s.front(), 6) + " s, " + std::to_string(R) + " actuator(s)");
  if (const nlohmann::json& src = c.evaluation.value("source", nlohmann::json()); src.is_object() && src.value("format", "") == "candump") {
    const nlohmann::json& r = src["replay"];
    row("source", "a CAN log, replayed through the controller with the settings it ran with: " + r["commands"].dump() +
                      " commands, " + r["equal"].dump() + " equal to the logged ones byte for byte, " + r["within_one_lsb"].dump() +
                      " within one LSB; physical floors are not on the bus");
  }
  if (c.limit != nullptr) {
    const nlohmann::json lj = analysis::limit_to_json(*c.limit, nlohmann::json::object());
    row("limit", html_escape(c.limit_path) + ": method " + html_escape(lj["method"].get<std::string>()) + ", tau_cr " +
                     gp_number(c.limit->tau_cr_s * 1e3, 5) + " ms, omega_cr " + gp_number(c.limit->omega_cr_rad_s, 5) + " rad/s, margin " +
                     gp_number(c.limit->margin_s * 1e3, 4) + " ms");
    row("loop", "tick " + gp_number(c.limit->dt_s * 1e3, 6) + " ms, " + std::to_string(c.limit->substeps) + " tick(s) per integration step, compensation " +
                    html_escape(compensation_text(lj["compensation"])) + ", actuator " + html_escape(lj["actuator"]["dynamics"].get<std::string>()));
  } else {
    row("limit", "none given (J1 searched over the benchmark's 50 lags)");
  }
  row("versions", html_escape(j.value("tool", std::string()) + " " + j.value("tool_version", std::string())));
  row("reference", html_escape(j["reference"].get<std::string>()));
  h << "</table>\n<h2>Metrics (vRTHS benchmark, Silva et al. 2020)</h2>\n<table>\n<tr><th>criterion</th><th>value</th><th>definition</th></tr>\n";
  const auto metric = [&](const char* k, double scale, const char* unit, const std::string& what) {
    h << "<tr><td>" << k << "</td><td>" << cell(m[k], scale, 4, unit) << "</td><td>" << what << "</td></tr>\n";
  };
  metric("J1_s", 1e3, " ms", "delay: the lag of the peak of the cross-correlation of command and measured");
  metric("J2", 100, " %", "RMS(x_m &minus; x_t) / RMS(x_t): tracking");
  metric("J3", 100, " %", "max|x_m &minus; x_t| / max|x_t|: peak tracking");
  metric("J4", 100, " %", "RMS error of the interface displacement against the reference");
  metric("J5", 100, " %", "peak error of the interface displacement against the reference");
  h << "<tr><td>peak displacement error</td><td>" << cell(j["peak_displacement_error_ratio"], 100, 4, " %")
    << "</td><td>(max|x_m| &minus; max|ref|) / max|ref|: the peaks' difference, as the paper's Table 6 gives it</td></tr>\n";
  const std::string f1 = j["j6_j9_floors"]["J6_J8"].is_null() ? "&ndash;" : j["j6_j9_floors"]["J6_J8"].dump();
  const std::string f2 = j["j6_j9_floors"]["J7_J9"].is_null() ? "&ndash;" : j["j6_j9_floors"]["J7_J9"].dump();
  const std::string none = "a floor no actuator imposes: this frame has no ";
  // A physical floor of a CAN log's replay: no frame carries it.
  const auto unrecorded = [&](const nlohmann::json& floor) {
    return !floor.is_null() && !floor_recorded(run, floor.get<std::size_t>() - 1)
               ? " (floor " + floor.dump() + " is not recorded: a physical floor, which no frame carries)"
               : std::string();
  };
  const std::string u1 = unrecorded(j["j6_j9_floors"]["J6_J8"]), u2 = unrecorded(j["j6_j9_floors"]["J7_J9"]);
  metric("J6", 100, " %", j["j6_j9_floors"]["J6_J8"].is_null() ? none + "such floor" : "RMS error of floor " + f1 + " against the reference" + u1);
  metric("J7", 100, " %", j["j6_j9_floors"]["J7_J9"].is_null() ? none + "second one" : "RMS error of floor " + f2 + " against the reference" + u2);
  metric("J8", 100, " %", j["j6_j9_floors"]["J6_J8"].is_null() ? none + "such floor" : "peak error of floor " + f1 + " against the reference" + u1);
  metric("J9", 100, " %", j["j6_j9_floors"]["J7_J9"].is_null() ? none + "second one" : "peak error of floor " + f2 + " against the reference" + u2);
  h << "<tr><td>dominant frequency</td><td>" << cell(j["dominant_frequency_rad_s"], 1, 5, " rad/s") << "</td><td>largest peak of the interface displacement's spectrum, up to the first trip or divergence</td></tr>\n";
  h << "<tr><td>growth frequency</td><td>" << cell(j["growth_frequency_rad_s"], 1, 5, " rad/s")
    << "</td><td>the same over the 2 s before a divergence or a trip of a motion monitor; the limit's omega_cr: " << cell(j["omega_cr_rad_s"], 1, 5, " rad/s")
    << "</td></tr>\n</table>\n";
  h << "<h2>Trips and events</h2>\n";
  if (j["trips"].is_null()) {
    h << "<p>Unknown: no summary.json beside the run.</p>\n";
  } else if (j["trips"].empty() && j["divergence_time_s"].is_null()) {
    h << "<p>None: the run neither tripped nor diverged.</p>\n";
  } else {
    h << "<table><tr><th>time [s]</th><th>event</th></tr>\n";
    for (const auto& t : j["trips"]) h << "<tr><td>" << gp_number(t["time_s"].get<double>(), 6) << "</td><td class=\"bad\">TRIPPED: " << html_escape(t["reason"].get<std::string>()) << "</td></tr>\n";
    if (!j["divergence_time_s"].is_null()) h << "<tr><td>" << gp_number(j["divergence_time_s"].get<double>(), 6) << "</td><td class=\"bad\">DIVERGED (10 x the reference's peak)</td></tr>\n";
    h << "</table>\n";
  }
  h << "<h2>Figures</h2>\n";
  bool any = false;
  for (const char* stem : {"time_history", "floors", "spectra", "synchronisation", "delay_estimates", "energy_indicator", "tracking_indicator"})
    for (const auto& f : files)
      if (f.first == std::string(stem) + ".svg") {
        h << "<figure>" << svg_body(f.second) << "<figcaption>" << stem << ".png, .svg"
          << (event && std::string(stem) != "spectra" && std::string(stem) != "synchronisation" ? ": the time axis ends 2 s after the first event"
                                                                                                : "")
          << "</figcaption></figure>\n";
        any = true;
      }
  if (!any) h << "<p>No figures: gnuplot is not installed (scripts/setup.sh installs gnuplot-nox); the .gp scripts and CSV files are written.</p>\n";
  h << "</body></html>\n";
  files.emplace_back("report.html", h.str());
  return files;
}

}  // namespace rths::sim
