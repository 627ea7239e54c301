#include "critical_delay.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "value_range.hpp"

namespace rths::analysis {
namespace {

// T(x, tau) = P + h U R in the local variable x, and its derivative in x, for Newton on det T.
struct TMatrices {
  Eigen::MatrixXcd T, dT_dx;
};

// h at x and dh/dx (dh/dsigma times dsigma/dx = 1 or dt).
DelayValue local_delay(const LoopModel& L, const DelayModel& d, cd x, double tau) {
  DelayValue h = evaluate_delay(d, from_local(L, x), tau);
  if (L.domain == Domain::discrete) h.dh_dsigma *= L.dt_s;
  return h;
}

TMatrices characteristic(const LoopModel& L, const DelayModel& d, cd x, double tau) {
  const DelayValue h = local_delay(L, d, x, tau);
  const Eigen::MatrixXcd U = L.U.cast<cd>();
  const Eigen::MatrixXcd UR = U * (L.R0.cast<cd>() + x * L.R1.cast<cd>());
  TMatrices t;
  t.T = L.P0.cast<cd>() + x * L.P1.cast<cd>() + (x * x) * L.P2.cast<cd>() + h.h * UR;
  t.dT_dx = L.P1.cast<cd>() + (2.0 * x) * L.P2.cast<cd>() + h.dh_dsigma * UR + h.h * (U * L.R1.cast<cd>());
  return t;
}

// Scale of the pole positions in x: the largest of the undelayed local poles.
double pole_scale_of(const std::vector<cd>& local_poles) {
  double s = 0.0;
  for (const cd& p : local_poles) s = std::max(s, std::abs(p));
  return std::max(s, 1e-12);
}

// Newton on det T(., tau): x <- x - 1 / tr(T^{-1} dT/dx).
bool newton_root(const LoopModel& L, const DelayModel& d, cd& x, double tau, double scale) {
  for (int it = 0; it < 25; ++it) {
    const TMatrices t = characteristic(L, d, x, tau);
    const Eigen::PartialPivLU<Eigen::MatrixXcd> lu(t.T);
    const cd tr = lu.solve(t.dT_dx).trace();
    if (!std::isfinite(tr.real()) || !std::isfinite(tr.imag())) return true;  // exactly singular: on the root
    if (std::abs(tr) == 0.0) return false;
    const cd step = -1.0 / tr;
    x += step;
    if (!std::isfinite(x.real()) || std::abs(x) > 1e6 * scale) return false;
    if (std::abs(step) < 1e-13 * std::max(scale, std::abs(x))) return true;
  }
  return false;
}

// d x / d tau at a simple root x of det T(x, tau).
// The eigenvalue of the r x r interface transfer G(y) nearest `target`.
cd interface_eigenvalue(const LoopModel& L, cd y, cd target) {
  const Eigen::MatrixXcd G = local_interface_transfer(L, y);
  if (G.rows() == 1) return G(0, 0);
  Eigen::ComplexEigenSolver<Eigen::MatrixXcd> es(G, false);
  cd best = es.eigenvalues()(0);
  for (Eigen::Index i = 1; i < es.eigenvalues().size(); ++i)
    if (std::abs(es.eigenvalues()(i) - target) < std::abs(best - target)) best = es.eigenvalues()(i);
  return best;
}

// h_x mu + h mu_x at a root x: the x-derivative of 1 + h mu, with mu_x by a central difference
// of the analytic mu.
cd root_condition_dx(const LoopModel& L, const DelayValue& h, cd x, cd mu) {
  const double eps = 1e-6 * std::max(std::abs(x), 1e-3);
  const cd dmu = (interface_eigenvalue(L, x + eps, mu) - interface_eigenvalue(L, x - eps, mu)) / (2.0 * eps);
  return h.dh_dsigma * mu + h.h * dmu;
}

cd local_root_sensitivity(const LoopModel& L, const DelayModel& d, cd x, double tau) {
  // On a root, det(I + h G) = 0: an eigenvalue mu of the r x r interface transfer G
  // equals -1/h. Differentiating 1 + h(x, tau) mu(x) = 0 gives
  //   d x / d tau = -h_tau mu / (h_x mu + h mu'),
  // with mu' by a central difference of the analytic mu (O(r^3 + M^3) work, no SVD of T).
  const DelayValue h = local_delay(L, d, x, tau);
  const cd mu = interface_eigenvalue(L, x, -1.0 / h.h);
  return -h.dh_dtau * mu / root_condition_dx(L, h, x, mu);
}

}  // namespace

const char* to_string(CrossingDirection d) {
  switch (d) {
    case CrossingDirection::destabilising: return "destabilising";
    case CrossingDirection::stabilising: return "stabilising";
    case CrossingDirection::tangent: return "tangent";
  }
  return "?";
}

cd root_sensitivity(const LoopModel& L, const DelayModel& d, cd sigma, double tau) {
  const cd dx = local_root_sensitivity(L, d, to_local(L, sigma), tau);
  return L.domain == Domain::discrete ? L.dt_s * dx : dx;
}

double pole_scale(const LoopModel& L) { return pole_scale_of(undelayed_local_poles(L)); }

std::optional<cd> continue_root(const LoopModel& L, const DelayModel& d, cd sigma, double tau_from,
                                double tau_to) {
  return continue_root(L, d, sigma, tau_from, tau_to, pole_scale(L));
}

std::optional<cd> continue_root(const LoopModel& L, const DelayModel& d, cd sigma, double tau_from,
                                double tau_to, double scale) {
  const double span = tau_to - tau_from;
  cd x = to_local(L, sigma);
  double tau = tau_from;
  double step = span / 16.0;
  const double min_step = std::abs(span) * 1e-7;
  while ((span > 0.0 && tau < tau_to) || (span < 0.0 && tau > tau_to)) {
    double next = tau + step;
    if ((span > 0.0 && next > tau_to) || (span < 0.0 && next < tau_to)) next = tau_to;
    cd trial = x + local_root_sensitivity(L, d, x, tau) * (next - tau);  // Euler predictor
    const double jump_limit = 0.2 * std::max(std::abs(x), 0.05 * scale);
    if (newton_root(L, d, trial, next, scale) && std::abs(trial - x) < jump_limit) {
      x = trial;
      tau = next;
      if (std::abs(step) < std::abs(span) / 4.0) step *= 1.5;
    } else {
      step *= 0.5;
      if (std::abs(step) < min_step) return std::nullopt;
    }
  }
  return from_local(L, x);
}

double pole_frequency(const LoopModel& L, cd sigma) {
  if (L.domain == Domain::continuous) return std::abs(sigma);
  return std::abs(std::log(sigma)) / L.dt_s;
}

double equivalent_damping(const LoopModel& L, cd sigma) {
  if (L.domain == Domain::continuous) return -sigma.real() / std::abs(sigma);
  const double lr = std::log(std::abs(sigma)), th = std::arg(sigma);
  return -lr / std::sqrt(lr * lr + th * th);
}

namespace {

// The inherent modes' poles from the undelayed poles: the upper half plane, by natural frequency.
std::vector<cd> mode_poles_of(const LoopModel& L, const std::vector<cd>& undelayed) {
  std::vector<cd> poles;
  for (const cd& p : undelayed)
    if (p.imag() > 0.0) poles.push_back(p);
  std::sort(poles.begin(), poles.end(),
            [&](cd a, cd b) { return pole_frequency(L, a) < pole_frequency(L, b); });
  return poles;
}

// inherent_mode_of() against the modes' poles, computed once per loop.
int inherent_mode_among(const LoopModel& L, const std::vector<cd>& poles, cd sigma, double* mode_hz);

}  // namespace

std::vector<cd> inherent_mode_poles(const LoopModel& L) { return mode_poles_of(L, undelayed_poles(L)); }

int inherent_mode_of(const LoopModel& L, cd sigma, double* mode_hz) {
  return inherent_mode_among(L, inherent_mode_poles(L), sigma, mode_hz);
}

namespace {

int inherent_mode_among(const LoopModel& L, const std::vector<cd>& poles, cd sigma, double* mode_hz) {
  // Compared in the local variable: near z = 1 every discrete pole is within w dt of the others.
  const cd x = to_local(L, sigma);
  int best = 0;
  double best_dist = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < poles.size(); ++i) {
    const double dist = std::abs(to_local(L, poles[i]) - x);
    if (dist < best_dist) {
      best_dist = dist;
      best = static_cast<int>(i) + 1;
    }
  }
  if (best == 0 || best_dist > 1e-4 * std::abs(to_local(L, poles[static_cast<std::size_t>(best - 1)]))) return 0;
  if (mode_hz != nullptr)
    *mode_hz = pole_frequency(L, poles[static_cast<std::size_t>(best - 1)]) / (2.0 * 3.14159265358979323846);
  return best;
}

// tau_cr of one delay model from the loop's boundary crossings (shared by every model of the loop).
CriticalDelayResult from_crossings(const LoopModel& L, bool stable_without_delay, const std::vector<cd>& mode_poles, double scale,
                                   const std::vector<BoundaryCrossing>& crossings, const DelayModel& method,
                                   double lambda, const CriticalDelayOptions& opt) {
  CriticalDelayResult res;
  res.method = method;
  res.lambda = lambda;
  res.searched_tau_max_s = opt.tau_max_s;
  if (!stable_without_delay) {
    res.unstable_without_delay = true;
    res.found = true;
    res.reason = no_crossing_reason(true, true, opt.tau_max_s);
    return res;  // tau_cr = 0
  }
  for (const BoundaryCrossing& x : crossings) {
    for (double tau : delays_for_phase(method, x.omega, x.phase, opt.tau_max_s)) {
      DelayCrossing c;
      c.tau_s = tau;
      c.omega_rad_s = x.omega;
      c.sigma = x.sigma;
      res.crossings.push_back(c);
    }
  }
  std::sort(res.crossings.begin(), res.crossings.end(),
            [](const DelayCrossing& a, const DelayCrossing& b) { return a.tau_s < b.tau_s; });
  if (res.crossings.size() > kReportedCrossings) res.crossings.resize(kReportedCrossings);
  for (DelayCrossing& c : res.crossings) {
    const cd ds = root_sensitivity(L, method, c.sigma, c.tau_s);
    c.rate = L.domain == Domain::continuous ? ds.real() : (std::conj(c.sigma) * ds).real() / std::abs(c.sigma);
    const double tol = 1e-9 * std::abs(ds);
    c.direction = c.rate > tol    ? CrossingDirection::destabilising
                  : c.rate < -tol ? CrossingDirection::stabilising
                                  : CrossingDirection::tangent;
  }
  if (res.crossings.empty()) {
    res.reason = no_crossing_reason(false, false, opt.tau_max_s);
    if (method.kind == DelayKind::pade) {
      // The loop's first crossing under the exact delay, which Pade-n cannot reach.
      const DelayModel exact{method.domain, DelayKind::exact, 1, method.dt_s};
      double tau = std::numeric_limits<double>::infinity(), omega = 0.0;
      for (const BoundaryCrossing& x : crossings) {
        const std::vector<double> taus = delays_for_phase(exact, x.omega, x.phase, opt.tau_max_s);
        if (!taus.empty() && taus.front() < tau) tau = taus.front(), omega = x.omega;
      }
      if (omega > 0.0) {
        char buf[256];
        std::snprintf(buf, sizeof buf,
                      "no crossing within the phase range of Pade-%d (w tau < %d pi); the loop does cross at "
                      "w = %.6g rad/s, where the exact delay is %.6g s: use an exact method",
                      method.pade_order, method.pade_order, omega, tau);
        res.reason = buf;
      }
    }
    return res;
  }

  const DelayCrossing& first = res.crossings.front();
  res.found = true;
  res.tau_cr_s = first.tau_s;
  res.omega_cr_rad_s = first.omega_rad_s;
  res.direction = first.direction;
  res.rate = first.rate;
  if (opt.trace_mode) {
    if (const auto origin = continue_root(L, method, first.sigma, first.tau_s, 0.0, scale))
      res.critical_mode = inherent_mode_among(L, mode_poles, *origin, &res.critical_mode_hz);
  }
  return res;
}

}  // namespace

std::string no_crossing_reason(bool found, bool unstable_without_delay, double searched_tau_max_s) {
  if (unstable_without_delay) return "unstable without delay";
  if (found) return "";
  char buf[96];
  std::snprintf(buf, sizeof buf, "stable for every delay up to %g s (the searched limit)", searched_tau_max_s);
  return buf;
}

std::string verified_range_error(const FrameMatrices& f, const std::vector<DelayModel>& methods) {
  char buf[320];
  const Eigen::VectorXd m = f.M.diagonal();
  if (m.size() > 0 && m.maxCoeff() > kMaxMassRatio * m.minCoeff()) {
    std::snprintf(buf, sizeof buf,
                  "story masses %g kg and %g kg differ by more than a factor %g, beyond the range the crossing "
                  "search is verified for",
                  m.minCoeff(), m.maxCoeff(), kMaxMassRatio);
    return buf;
  }
  double w1 = -1.0;  // the frame's lowest natural frequency, solved once for all discrete methods
  for (const DelayModel& d : methods) {
    if (d.domain != Domain::discrete) continue;
    if (!(d.dt_s <= kTimeStepRange.hi)) {
      std::snprintf(buf, sizeof buf, "time step %g s: the discrete methods take dt <= %g s", d.dt_s, kTimeStepRange.hi);
      return buf;
    }
    if (w1 < 0.0) w1 = natural_frequencies(f).minCoeff();
    if (!(w1 * d.dt_s >= kMinOmegaDt)) {
      std::snprintf(buf, sizeof buf,
                    "time step %g s: the frame's lowest natural frequency %g rad/s gives w dt = %.3g, below %g, the smallest "
                    "the discrete crossing search is verified for (use dt >= %.3g s)",
                    d.dt_s, w1, w1 * d.dt_s, kMinOmegaDt, kMinOmegaDt / w1);
      return buf;
    }
  }
  return "";
}

std::vector<CriticalDelayResult> critical_delays(const FrameMatrices& f, const std::vector<DelayModel>& methods,
                                                 double lambda, const CriticalDelayOptions& opt) {
  if (const std::string e = verified_range_error(f, methods); !e.empty()) throw std::invalid_argument(e);
  struct Loop {
    Domain domain;
    double dt;
    LoopModel model;
    bool stable;
    std::vector<cd> mode_poles;  // the undelayed poles of the inherent modes: one eigen-solve per loop
    double scale;                // pole_scale(): the largest undelayed local pole
    std::vector<BoundaryCrossing> crossings;
  };
  std::vector<Loop> loops;
  std::vector<CriticalDelayResult> out;
  out.reserve(methods.size());
  for (const DelayModel& m : methods) {
    if (opt.progress) opt.progress(static_cast<double>(out.size()) / static_cast<double>(methods.size()), m.method_name());
    const double dt = m.domain == Domain::discrete ? m.dt_s : 0.0;
    auto it = std::find_if(loops.begin(), loops.end(), [&](const Loop& l) { return l.domain == m.domain && l.dt == dt; });
    if (it == loops.end()) {
      LoopModel L = m.domain == Domain::continuous ? continuous_loop(f) : discrete_loop(f, dt, lambda);
      std::vector<cd> local = undelayed_local_poles(L);
      const bool st = std::all_of(local.begin(), local.end(), [&](cd x) { return boundary_distance(L, x) < 0.0; });
      const double scale = pole_scale_of(local);
      for (cd& p : local) p = from_local(L, p);
      std::vector<cd> modes = mode_poles_of(L, local);
      std::vector<BoundaryCrossing> xs = st ? boundary_crossings(L) : std::vector<BoundaryCrossing>{};
      loops.push_back({m.domain, dt, std::move(L), st, std::move(modes), scale, std::move(xs)});
      it = std::prev(loops.end());
    }
    out.push_back(from_crossings(it->model, it->stable, it->mode_poles, it->scale, it->crossings, m, lambda, opt));
  }
  return out;
}

std::optional<double> tau_cr_sensitivity(const std::function<FrameMatrices(double)>& frame_at, const DelayModel& method,
                                         double lambda, const CriticalDelayResult& nominal) {
  if (!nominal.found || nominal.unstable_without_delay || nominal.crossings.empty()) return std::nullopt;
  const auto loop = [&](double q) {
    const FrameMatrices f = frame_at(q);
    return method.domain == Domain::continuous ? continuous_loop(f) : discrete_loop(f, method.dt_s, lambda);
  };
  const LoopModel L = loop(1.0);
  const cd x = to_local(L, nominal.crossings.front().sigma);
  const double tau = nominal.tau_cr_s;
  const DelayValue h = local_delay(L, method, x, tau);
  const cd mu = interface_eigenvalue(L, x, -1.0 / h.h);
  // mu_q at the fixed point x: the loop's matrices at q = 1 +- eps (linear in q for the
  // continuous loop, smooth for the discrete one).
  const double eps = 1e-6;
  const cd dmu_dq = (interface_eigenvalue(loop(1.0 + eps), x, mu) - interface_eigenvalue(loop(1.0 - eps), x, mu)) / (2.0 * eps);
  const cd dx_dq = -h.h * dmu_dq / root_condition_dx(L, h, x, mu);
  const cd dx_dtau = local_root_sensitivity(L, method, x, tau);
  // The root stays on the boundary: g(x) = Re x, or Re x + dt |x|^2 / 2, with dg = Re(c dx).
  const cd c = L.domain == Domain::continuous ? cd(1.0) : 1.0 + L.dt_s * std::conj(x);
  const double g_tau = (c * dx_dtau).real();
  if (g_tau == 0.0) return std::nullopt;  // a tangent crossing: tau_cr is not differentiable there
  return -(c * dx_dq).real() / g_tau;
}

CriticalDelayResult critical_delay(const FrameMatrices& f, const DelayModel& method, double lambda,
                                   const CriticalDelayOptions& opt) {
  return critical_delays(f, {method}, lambda, opt).front();
}

}  // namespace rths::analysis
