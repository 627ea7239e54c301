#include "locus.hpp"

#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>

#include "frame_matrices.hpp"
#include "methods.hpp"
#include "plot.hpp"

namespace rths::analysis {
namespace {

using cd = std::complex<double>;
const cd kLost(std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN());

std::string column_name(const ModeTrack& t) {
  std::string name = t.method.method_name();
  if (t.method.kind == DelayKind::pade) name += std::to_string(t.method.pade_order);
  return name + "_mode" + std::to_string(t.mode);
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
        const auto next = continue_root(L, m, s, d.tau_s[k - 1], d.tau_s[k]);
        s = next ? *next : kLost;
        t.pole.push_back(s);
      }
      d.tracks.push_back(std::move(t));
    }
  }
  return d;
}

std::vector<std::string> locus_plot_scripts() { return {"root_locus_s.gp", "root_locus_z.gp", "damping.gp"}; }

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

  // Plot ranges around the inherent modes.
  double wmax = 0.0;
  for (const cd& p : inherent_mode_poles(Lc)) wmax = std::max(wmax, std::abs(p));
  const double tau_ms = d.tau_s.back() * 1e3;
  std::ostringstream dt_label;
  dt_label << "dt = " << d.dt_s << " s";
  {
    std::ostringstream g;
    g << "set terminal pngcairo noenhanced size 1000,800 font ',11'\nset output 'root_locus_s.png'\n"
      << "set datafile separator ','\nset key off\nset grid\n"
      << "set title " << gp_quote(model.name + ": continuous Pade-" + std::to_string(d.pade_order) +
                                  " root locus, tau = 0 .. " + std::to_string(tau_ms).substr(0, 6) + " ms")
      << "\nset xlabel 'Re s [rad/s]'\nset ylabel 'Im s [rad/s]'\n"
      << "set xrange [" << -0.3 * wmax << ":" << 0.15 * wmax << "]\nset yrange [0:" << 1.25 * wmax << "]\n"
      << "set cblabel 'tau [ms]'\nset palette rgb 33,13,10\nset arrow from 0, graph 0 to 0, graph 1 nohead lw 2\n"
      << "plot 'poles_continuous_pade.csv' skip 1 using 2:3:($1*1000) with points pt 7 ps 0.5 palette\n";
    out.emplace_back("root_locus_s.gp", g.str());
  }
  {
    const double th = std::min(std::numbers::pi, 1.3 * wmax * d.dt_s);
    std::ostringstream g;
    g << "set terminal pngcairo noenhanced size 1000,800 font ',11'\nset output 'root_locus_z.png'\n"
      << "set datafile separator ','\nset key off\nset grid\nset size ratio -1\n"
      << "set title " << gp_quote(model.name + ": discrete (Gui-lambda, bilinear Pade-" +
                                  std::to_string(d.pade_order) + ") root locus, " + dt_label.str())
      << "\nset xlabel 'Re z'\nset ylabel 'Im z'\n"
      << "set xrange [" << std::cos(th) - 0.08 * th << ":" << 1.0 + 0.08 * th << "]\n"
      << "set yrange [0:" << std::sin(th) + 0.08 * th << "]\n"
      << "set cblabel 'tau [ms]'\nset palette rgb 33,13,10\nset parametric\nset trange [0:pi]\nset samples 2000\n"
      << "plot cos(t),sin(t) with lines lc 'black' lw 2, "
      << "'poles_discrete_pade.csv' skip 1 using 2:3:($1*1000) with points pt 7 ps 0.5 palette\n";
    out.emplace_back("root_locus_z.gp", g.str());
  }
  {
    std::ostringstream g;
    g << "set terminal pngcairo noenhanced size 1000,700 font ',11'\nset output 'damping.png'\n"
      << "set datafile separator ','\nset key outside right\nset grid\n"
      << "set title " << gp_quote(model.name + ": equivalent damping ratio of each inherent mode, " + dt_label.str())
      << "\nset xlabel 'tau [ms]'\nset ylabel 'equivalent damping ratio'\nset xzeroaxis lw 2\nplot ";
    for (std::size_t i = 0; i < d.tracks.size(); ++i) {
      const ModeTrack& t = d.tracks[i];
      const int dash = t.method.kind == DelayKind::pade ? 1 : 2;
      const int width = t.method.domain == Domain::continuous ? 2 : 3;
      g << (i ? ", " : "") << "'damping.csv' skip 1 using ($1*1000):" << (i + 2) << " with lines dt " << dash
        << " lw " << width << " title " << gp_quote(column_name(t));
    }
    g << "\n";
    out.emplace_back("damping.gp", g.str());
  }
  return out;
}

}  // namespace rths::analysis
