#include "locus.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <sstream>

#include "frame_matrices.hpp"
#include "interface_loop.hpp"
#include "methods.hpp"
#include "plot.hpp"

namespace rths::analysis {
namespace {

using cd = std::complex<double>;
const cd kLost(std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN());

// value with `decimals` decimals: "6.2300".
std::string fixed(double value, int decimals) {
  char b[48];
  std::snprintf(b, sizeof b, "%.*f", decimals, value);
  return b;
}

std::string column_name(const ModeTrack& t) {
  std::string name = t.method.method_name();
  if (t.method.kind == DelayKind::pade) name += std::to_string(t.method.pade_order);
  return name + "_mode" + std::to_string(t.mode);
}

// The smallest box that holds the upper half of a method's mode tracks (and `extra` points),
// padded by a tenth of its size on every side.
struct PlotBox {
  double x0 = 0, x1 = 0, y0 = 0, y1 = 0;
  double span() const { return std::max(x1 - x0, y1 - y0); }
  // Widens the shorter side about its middle to width / height = aspect.
  void fit_aspect(double aspect) {
    const double w = x1 - x0, h = y1 - y0;
    if (w < aspect * h) {
      const double m = 0.5 * (x0 + x1);
      x0 = m - 0.5 * aspect * h;
      x1 = m + 0.5 * aspect * h;
    } else {
      const double m = 0.5 * (y0 + y1);
      y0 = m - 0.5 * w / aspect;
      y1 = m + 0.5 * w / aspect;
    }
  }
};

PlotBox track_box(const LocusData& d, std::size_t method, const std::vector<cd>& extra) {
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  auto take = [&](cd p) {
    if (std::isnan(p.real()) || p.imag() < 0.0) return;
    x0 = std::min(x0, p.real()), x1 = std::max(x1, p.real()), y0 = std::min(y0, p.imag()), y1 = std::max(y1, p.imag());
  };
  const DelayModel& m = d.critical[method].method;
  for (const ModeTrack& t : d.tracks)
    if (t.method.domain == m.domain && t.method.kind == m.kind)
      for (const cd& p : t.pole) take(p);
  for (const cd& p : extra) take(p);
  if (!(x1 >= x0)) return {-1, 1, 0, 1};
  const double pad = 0.1 * std::max({x1 - x0, y1 - y0, 1e-9});
  return {x0 - pad, x1 + pad, std::max(0.0, y0 - pad), y1 + pad};
}

// "mode 2 (8.069 Hz)": its undelayed frequency, from the continuous tracks.
// Built by appending: g++ 12 -O3 misreads "literal" + std::string&& as an overlapping copy
// (-Wrestrict), as in value_range's describe().
std::string mode_name(const LocusData& d, int mode) {
  std::string s = "mode ";
  s += std::to_string(mode);
  for (const ModeTrack& t : d.tracks)
    if (t.mode == mode && t.method.domain == Domain::continuous && !t.pole.empty() && !std::isnan(t.pole[0].real())) {
      s += " (";
      s += gp_number(std::abs(t.pole[0]) / (2.0 * std::numbers::pi));
      s += " Hz)";
      break;
    }
  return s;
}

// Each mode's name beside its undelayed pole, for the method of d.critical[method].
template <typename Map>
std::string mode_labels(const LocusData& d, std::size_t method, Map at) {
  std::ostringstream g;
  const DelayModel& m = d.critical[method].method;
  for (const ModeTrack& t : d.tracks) {
    if (t.method.domain != m.domain || t.method.kind != m.kind || t.pole.empty() || std::isnan(t.pole[0].real())) continue;
    const cd p = at(t.pole[0].imag() >= 0.0 ? t.pole[0] : std::conj(t.pole[0]));
    g << "set label " << gp_quote(mode_name(d, t.mode) + ", tau = 0") << " at " << gp_number(p.real(), 12) << ","
      << gp_number(p.imag(), 12) << " right offset -1,0.8 front\n";
  }
  return g.str();
}

// The crossing at tau_cr as a ringed point with tau_cr and omega_cr beside it.
std::string crossing_mark(const CriticalDelayResult& r, cd at) {
  if (!r.found) return "";
  std::ostringstream g;
  g << "set object circle at " << gp_number(at.real(), 12) << "," << gp_number(at.imag(), 12)
    << " size screen 0.012 fc 'black' lw 2 front\n"
    << "set label \"tau_cr = " << fixed(r.tau_cr_s * 1e3, 4) << " ms\\nomega_cr = " << fixed(r.omega_cr_rad_s, 3)
    << " rad/s\" at " << gp_number(at.real(), 12) << "," << gp_number(at.imag(), 12) << " left offset 1.5,-1.5 front\n";
  return g.str();
}

// The line style of a method in the damping plot: Pade solid, exact dashed; discrete thicker.
std::string method_style(const DelayModel& m) {
  return std::string("dt ") + (m.kind == DelayKind::pade ? "1" : "2") + " lw " + (m.domain == Domain::continuous ? "2" : "3.5");
}

std::string method_label(const DelayModel& m) {
  std::string s = m.method_name();
  if (m.kind == DelayKind::pade) (s += '-') += std::to_string(m.pade_order);  // appended: see mode_name
  return s;
}

}  // namespace

LocusData compute_locus(const FrameModel& model, const LocusOptions& opt) {
  LocusData d;
  d.dt_s = opt.dt_s;
  d.pade_order = opt.pade_order;
  const FrameMatrices f = assemble_frame(model.stories);
  const std::vector<DelayModel> methods = select_methods(std::nullopt, opt.pade_order, opt.dt_s);
  d.critical = critical_delays(f, methods, model.integration.lambda);

  double tau_max = opt.tau_max_s;
  if (tau_max <= 0.0) {
    for (const CriticalDelayResult& r : d.critical)
      if (r.found) tau_max = std::max(tau_max, 1.5 * r.tau_cr_s);
    if (tau_max <= 0.0) tau_max = 0.02;  // stable for every delay: show the first 20 ms
  }
  const int steps = std::max(opt.steps, 2);
  for (int k = 0; k <= steps; ++k) d.tau_s.push_back(tau_max * k / steps);

  const LoopModel Lc = continuous_loop(f);
  const LoopModel Ld = discrete_loop(f, opt.dt_s, model.integration.lambda);
  for (double tau : d.tau_s) {
    d.continuous_pade_poles.push_back(closed_loop_poles(Lc, methods[0], tau));
    d.discrete_pade_poles.push_back(closed_loop_poles(Ld, methods[1], tau));
  }

  for (const DelayModel& m : methods) {
    const LoopModel& L = m.domain == Domain::continuous ? Lc : Ld;
    const std::vector<cd> start = inherent_mode_poles(L);
    const double scale = pole_scale(L);
    for (std::size_t i = 0; i < start.size(); ++i) {
      ModeTrack t;
      t.method = m;
      t.mode = static_cast<int>(i) + 1;
      cd s = start[i];
      t.pole.push_back(s);
      for (std::size_t k = 1; k < d.tau_s.size(); ++k) {
        if (std::isnan(s.real())) {
          t.pole.push_back(kLost);
          continue;
        }
        const auto next = continue_root(L, m, s, d.tau_s[k - 1], d.tau_s[k], scale);
        s = next ? *next : kLost;
        t.pole.push_back(s);
      }
      d.tracks.push_back(std::move(t));
    }
  }
  return d;
}

std::vector<std::string> locus_plot_scripts() {
  return {"root_locus_s.gp", "root_locus_z.gp", "damping.gp", "bode.gp", "nyquist.gp"};
}

OutputFiles locus_outputs(const FrameModel& model, const LocusData& d) {
  OutputFiles out;
  auto poles_csv = [&](const std::vector<std::vector<cd>>& poles) {
    std::ostringstream o;
    o.precision(10);
    o << "tau_s,re,im\n";
    for (std::size_t k = 0; k < d.tau_s.size(); ++k)
      for (const cd& p : poles[k]) o << d.tau_s[k] << ',' << p.real() << ',' << p.imag() << '\n';
    return o.str();
  };
  out.emplace_back("poles_continuous_pade.csv", poles_csv(d.continuous_pade_poles));
  out.emplace_back("poles_discrete_pade.csv", poles_csv(d.discrete_pade_poles));

  const FrameMatrices f = assemble_frame(model.stories);
  const LoopModel Lc = continuous_loop(f);
  const LoopModel Ld = discrete_loop(f, d.dt_s, model.integration.lambda);
  {
    std::ostringstream o;
    o.precision(10);
    o << "method,pade_order,mode,tau_s,re,im,frequency_hz,zeta_eq\n";
    for (const ModeTrack& t : d.tracks) {
      const LoopModel& L = t.method.domain == Domain::continuous ? Lc : Ld;
      for (std::size_t k = 0; k < d.tau_s.size(); ++k) {
        const cd p = t.pole[k];
        if (std::isnan(p.real())) continue;
        o << t.method.method_name() << ',' << (t.method.kind == DelayKind::pade ? std::to_string(t.method.pade_order) : "")
          << ',' << t.mode << ',' << d.tau_s[k] << ',' << p.real() << ',' << p.imag() << ','
          << pole_frequency(L, p) / (2.0 * std::numbers::pi) << ',' << equivalent_damping(L, p) << '\n';
      }
    }
    out.emplace_back("mode_tracks.csv", o.str());
  }
  {
    std::ostringstream o;
    o.precision(8);
    o << "tau_s";
    for (const ModeTrack& t : d.tracks) o << ',' << column_name(t);
    o << '\n';
    for (std::size_t k = 0; k < d.tau_s.size(); ++k) {
      o << d.tau_s[k];
      for (const ModeTrack& t : d.tracks) {
        const LoopModel& L = t.method.domain == Domain::continuous ? Lc : Ld;
        o << ',';
        if (!std::isnan(t.pole[k].real())) o << equivalent_damping(L, t.pole[k]);
      }
      o << '\n';
    }
    out.emplace_back("damping.csv", o.str());
  }
  out.emplace_back("critical_delay.json", critical_delay_document(model, d.critical).dump(2) + "\n");

  const double tau_ms = d.tau_s.back() * 1e3;
  const std::string dt_text = "dt = " + gp_number(d.dt_s, 6) + " s";
  const std::string tau_text = "tau = 0 .. " + gp_number(tau_ms) + " ms (colour)";
  // The colour bar spans exactly the delays drawn, as the title says.
  const std::string colour = "set cblabel 'tau [ms]'\nset cbrange [0:" + gp_number(tau_ms, 8) + "]\nset palette rgb 33,13,10\n";
  {
    const PlotBox box = track_box(d, 0, {});
    std::ostringstream g;
    g << "set datafile separator ','\nset key off\nset grid\n"
      << "set title " << gp_quote(model.name + ": continuous Pade-" + std::to_string(d.pade_order) + " root locus, " + tau_text)
      << "\nset xlabel 'Re s [rad/s]'\nset ylabel 'Im s [rad/s]'\n"
      << "set xrange [" << std::min(box.x0, -0.05 * box.span()) << ":" << std::max(box.x1, 0.05 * box.span()) << "]\n"
      << "set yrange [" << box.y0 << ":" << box.y1 << "]\n"
      << colour << "set arrow from 0, graph 0 to 0, graph 1 nohead lw 2\n"
      << mode_labels(d, 0, [](cd p) { return p; }) << crossing_mark(d.critical[0], cd(0.0, d.critical[0].omega_cr_rad_s))
      << "plot 'poles_continuous_pade.csv' skip 1 using 2:3:($1*1000) with points pt 7 ps 0.5 palette\n";
    out.emplace_back("root_locus_s.gp", gp_png_and_svg("root_locus_s", 1000, 800, 11, g.str()));
  }
  {
    // The poles of a fine step sit in a small part of the circle: the box is theirs, widened to
    // the plot's shape so that the circle stays round (size ratio -1) and the figure is filled.
    const CriticalDelayResult& c = d.critical[1];
    std::vector<cd> extra;
    if (c.found) extra.push_back(std::polar(1.0, c.omega_cr_rad_s * d.dt_s));
    PlotBox box = track_box(d, 1, extra);
    box.fit_aspect(1.15);
    std::ostringstream g;
    g << "set datafile separator ','\nset key off\nset grid\nset size ratio -1\n"
      << "set title " << gp_quote(model.name + ": discrete (Gui-lambda, bilinear Pade-" + std::to_string(d.pade_order) +
                                  ") root locus, " + dt_text + ", " + tau_text)
      << "\nset xlabel 'Re z'\nset ylabel 'Im z'\n"
      << "set xrange [" << box.x0 << ":" << box.x1 << "]\nset yrange [" << box.y0 << ":" << box.y1 << "]\n" << colour
      << mode_labels(d, 1, [](cd p) { return p; })
      << crossing_mark(c, c.found ? std::polar(1.0, c.omega_cr_rad_s * d.dt_s) : cd(0.0, 0.0))
      << "set parametric\nset trange [0:2*pi]\nset samples 4000\n"
      << "plot cos(t),sin(t) with lines lc 'black' lw 2, "
      << "'poles_discrete_pade.csv' skip 1 using 2:3:($1*1000) with points pt 7 ps 0.5 palette\n";
    out.emplace_back("root_locus_z.gp", gp_png_and_svg("root_locus_z", 1000, 800, 11, g.str()));
  }
  {
    // One colour per mode, one line style per method: the four methods' curves of a mode lie on
    // top of each other, so the key names the modes and the methods once each, and each method's
    // tau_cr is a vertical line in its style.
    std::ostringstream g;
    g << "set datafile separator ','\nset key outside right top\nset grid\n"
      << "set title " << gp_quote(model.name + ": equivalent damping ratio of each inherent mode, " + dt_text)
      << "\nset xlabel 'tau [ms]'\nset ylabel 'equivalent damping ratio'\nset xzeroaxis lw 2\n"
      << "set xrange [0:" << gp_number(tau_ms, 8) << "]\n";
    for (std::size_t i = 0; i < d.critical.size(); ++i) {
      const CriticalDelayResult& r = d.critical[i];
      if (r.found)
        g << "set arrow from " << gp_number(r.tau_cr_s * 1e3, 10) << ", graph 0 to " << gp_number(r.tau_cr_s * 1e3, 10)
          << ", graph 1 nohead lc 'gray30' " << method_style(r.method) << "\n";
    }
    g << "plot ";
    int modes = 0;
    for (std::size_t i = 0; i < d.tracks.size(); ++i) {
      const ModeTrack& t = d.tracks[i];
      modes = std::max(modes, t.mode);
      g << (i ? ", " : "") << "'damping.csv' skip 1 using ($1*1000):" << (i + 2) << " with lines lc " << t.mode << " "
        << method_style(t.method) << " notitle";
    }
    for (int mode = 1; mode <= modes; ++mode)
      g << ", NaN with lines lc " << mode << " lw 3 title " << gp_quote(mode_name(d, mode));
    for (const CriticalDelayResult& r : d.critical)
      g << ", NaN with lines lc 'gray30' " << method_style(r.method) << " title "
        << gp_quote(method_label(r.method) + (r.found ? std::string(": tau_cr ").append(fixed(r.tau_cr_s * 1e3, 4)).append(" ms")
                                                      : std::string(": no tau_cr")));
    g << "\n";
    out.emplace_back("damping.gp", gp_png_and_svg("damping", 1100, 700, 11, g.str()));
  }
  if (f.interfaces() == 1) {
    const Eigen::VectorXd wn = natural_frequencies(f);
    const InterfaceResponse fr = interface_frequency_response(f, 0.1 * wn.minCoeff(), 20.0 * wn.maxCoeff(), 4000);
    std::ostringstream csv;
    csv.precision(10);
    csv << "omega_rad_s,magnitude_db,phase_deg,re,im\n";
    for (std::size_t i = 0; i < fr.L.size(); ++i)
      csv << fr.omega_rad_s[i] << ',' << 20.0 * std::log10(std::abs(fr.L[i])) << ',' << fr.phase_deg[i] << ',' << fr.L[i].real()
          << ',' << fr.L[i].imag() << '\n';
    out.emplace_back("interface_loop.csv", csv.str());
    std::string margin = "no gain crossover: |L| < 1 or > 1 at every frequency drawn";
    double wc = 0.0, pm_deg = 0.0;
    if (fr.smallest >= 0) {
      const GainCrossover& c = fr.crossovers[static_cast<std::size_t>(fr.smallest)];
      wc = c.omega_rad_s;
      pm_deg = c.phase_margin_rad * 180.0 / std::numbers::pi;
      margin = "|L| = 1 at " + fixed(wc, 3) + " rad/s, phase margin " + fixed(pm_deg, 2) + " deg: delay margin PM/omega = " +
               fixed(c.delay_margin_s * 1e3, 4) + " ms";
    }
    {
      // The phase at the crossover, on the unwrapped curve, and the -180 + 360 k line below it.
      double ph = 0.0;
      for (std::size_t i = 0; i + 1 < fr.omega_rad_s.size(); ++i)
        if (fr.omega_rad_s[i] <= wc && wc <= fr.omega_rad_s[i + 1]) ph = fr.phase_deg[i];
      std::ostringstream g;
      g << "set datafile separator ','\nset multiplot layout 2,1 title " << gp_quote(model.name + ": the interface loop L(j omega), open loop")
        << "\nset logscale x\nset grid\nset key off\nset xrange [" << fr.omega_rad_s.front() << ":" << fr.omega_rad_s.back() << "]\n";
      if (fr.smallest >= 0)
        g << "set arrow 1 from " << wc << ", graph 0 to " << wc << ", graph 1 nohead dt 2 lc 'red'\n";
      g << "set ylabel '|L| [dB]'\n"
        << "plot 'interface_loop.csv' skip 1 using 1:2 with lines lw 2 lc 'blue', 0 with lines lc 'black' lw 1.5\n"
        << "set xlabel 'omega [rad/s]'\nset ylabel 'arg L [deg]'\n";
      if (fr.smallest >= 0)
        g << "set arrow 2 from " << wc << "," << ph - pm_deg << " to " << wc << "," << ph << " heads lw 2 lc 'red' front\n"
          << "set label 1 " << gp_quote(margin) << " at graph 0.98, graph 0.6 right front tc 'red'\n";
      g << "plot 'interface_loop.csv' skip 1 using 1:3 with lines lw 2 lc 'blue', " << ph - pm_deg << " with lines lc 'black' lw 1.5\n"
        << "unset multiplot\n";
      out.emplace_back("bode.gp", gp_png_and_svg("bode", 1000, 800, 11, g.str()));
    }
    {
      std::ostringstream g;
      g << "set datafile separator ','\nset grid\nset size ratio -1\nset key top left\n"
        << "set title " << gp_quote(model.name + ": Nyquist plot of the interface loop L(j omega) (|L| <= 2.5 shown)")
        << "\nset xlabel 'Re L'\nset ylabel 'Im L'\nset xrange [-2.5:2.5]\nset yrange [-2.5:2.5]\n"
        << "set label 1 '-1' at -1,0 right offset -0.8,0.8 front\n"
        << "set object 1 circle at -1,0 size 0.03 fc 'black' fs solid front\n";
      if (fr.smallest >= 0) {
        const std::complex<double> at = interface_loop(f, wc);
        g << "set object 2 circle at " << at.real() << "," << at.imag() << " size 0.07 fc 'red' lw 2 front\n"
          << "set label 2 " << gp_quote(margin) << " at graph 0.5, graph 0.04 center front tc 'red'\n";
      }
      g << "set parametric\nset trange [0:2*pi]\nset samples 1000\n"
        << "plot 'interface_loop.csv' skip 1 using 4:5 with lines lw 2 lc 'blue' title 'omega > 0', "
        << "'interface_loop.csv' skip 1 using 4:(-$5) with lines dt 2 lc 'blue' title 'omega < 0', "
        << "cos(t),sin(t) with lines lc 'gray40' title '|L| = 1'\n";
      out.emplace_back("nyquist.gp", gp_png_and_svg("nyquist", 900, 900, 11, g.str()));
    }
  }
  return out;
}

}  // namespace rths::analysis
