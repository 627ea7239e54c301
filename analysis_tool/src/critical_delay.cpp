#include "critical_delay.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>

namespace rths::analysis {
namespace {

// T(sigma, tau) = P + h U R and its derivative in sigma, for Newton on det T.
struct TMatrices {
  Eigen::MatrixXcd T, dT_dsigma;
};

TMatrices characteristic(const LoopModel& L, const DelayModel& d, cd sigma, double tau) {
  const DelayValue h = evaluate_delay(d, sigma, tau);
  const Eigen::MatrixXcd U = L.U.cast<cd>();
  const Eigen::MatrixXcd R = eval_R(L, sigma);
  const Eigen::MatrixXcd UR = U * R;
  TMatrices t;
  t.T = eval_P(L, sigma) + h.h * UR;
  t.dT_dsigma = L.P1.cast<cd>() + (2.0 * sigma) * L.P2.cast<cd>() + h.dh_dsigma * UR +
                h.h * (U * L.R1.cast<cd>());
  return t;
}

// Scale of the pole positions: the largest natural frequency (continuous) or 1 (discrete).
double pole_scale(const LoopModel& L) {
  if (L.domain == Domain::discrete) return 1.0;
  double s = 0.0;
  for (const cd& p : undelayed_poles(L)) s = std::max(s, std::abs(p));
  return std::max(s, 1e-12);
}

// Newton on det T(., tau): sigma <- sigma - 1 / tr(T^{-1} dT/dsigma).
bool newton_root(const LoopModel& L, const DelayModel& d, cd& sigma, double tau, double scale) {
  for (int it = 0; it < 25; ++it) {
    const TMatrices t = characteristic(L, d, sigma, tau);
    const Eigen::PartialPivLU<Eigen::MatrixXcd> lu(t.T);
    const cd tr = lu.solve(t.dT_dsigma).trace();
    if (!std::isfinite(tr.real()) || !std::isfinite(tr.imag())) return true;  // exactly singular: on the root
    if (std::abs(tr) == 0.0) return false;
    const cd step = -1.0 / tr;
    sigma += step;
    if (!std::isfinite(sigma.real()) || std::abs(sigma) > 1e6 * scale) return false;
    if (std::abs(step) < 1e-13 * std::max(scale, std::abs(sigma))) return true;
  }
  return false;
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
  // On a root, det(I + h G(sigma)) = 0: an eigenvalue mu of the r x r interface transfer G
  // equals -1/h. Differentiating 1 + h(sigma, tau) mu(sigma) = 0 gives
  //   d sigma / d tau = -h_tau mu / (h_sigma mu + h mu'),
  // with mu' by a central difference of the analytic mu (O(r^3 + M^3) work, no SVD of T).
  const DelayValue h = evaluate_delay(d, sigma, tau);
  const cd target = -1.0 / h.h;
  auto mu_near = [&](cd s) {
    const Eigen::MatrixXcd G = interface_transfer(L, s);
    if (G.rows() == 1) return G(0, 0);
    Eigen::ComplexEigenSolver<Eigen::MatrixXcd> es(G, false);
    cd best = es.eigenvalues()(0);
    for (Eigen::Index i = 1; i < es.eigenvalues().size(); ++i)
      if (std::abs(es.eigenvalues()(i) - target) < std::abs(best - target)) best = es.eigenvalues()(i);
    return best;
  };
  const double eps = 1e-6 * std::max(std::abs(sigma), L.domain == Domain::discrete ? 1.0 : 1e-3);
  const cd mu = mu_near(sigma);
  const cd dmu = (mu_near(sigma + eps) - mu_near(sigma - eps)) / (2.0 * eps);
  return -h.dh_dtau * mu / (h.dh_dsigma * mu + h.h * dmu);
}

std::optional<cd> continue_root(const LoopModel& L, const DelayModel& d, cd sigma, double tau_from,
                                double tau_to) {
  const double scale = pole_scale(L);
  const double span = tau_to - tau_from;
  double tau = tau_from;
  double step = span / 16.0;
  const double min_step = std::abs(span) * 1e-7;
  while ((span > 0.0 && tau < tau_to) || (span < 0.0 && tau > tau_to)) {
    double next = tau + step;
    if ((span > 0.0 && next > tau_to) || (span < 0.0 && next < tau_to)) next = tau_to;
    cd trial = sigma + root_sensitivity(L, d, sigma, tau) * (next - tau);  // Euler predictor
    const double jump_limit = 0.2 * std::max(std::abs(sigma), 0.05 * scale);
    if (newton_root(L, d, trial, next, scale) && std::abs(trial - sigma) < jump_limit) {
      sigma = trial;
      tau = next;
      if (std::abs(step) < std::abs(span) / 4.0) step *= 1.5;
    } else {
      step *= 0.5;
      if (std::abs(step) < min_step) return std::nullopt;
    }
  }
  return sigma;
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

std::vector<cd> inherent_mode_poles(const LoopModel& L) {
  std::vector<cd> poles;
  for (const cd& p : undelayed_poles(L))
    if (p.imag() > 0.0) poles.push_back(p);
  std::sort(poles.begin(), poles.end(),
            [&](cd a, cd b) { return pole_frequency(L, a) < pole_frequency(L, b); });
  return poles;
}

int inherent_mode_of(const LoopModel& L, cd sigma, double* mode_hz) {
  const std::vector<cd> poles = inherent_mode_poles(L);
  int best = 0;
  double best_dist = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < poles.size(); ++i) {
    const double dist = std::abs(poles[i] - sigma);
    if (dist < best_dist) {
      best_dist = dist;
      best = static_cast<int>(i) + 1;
    }
  }
  if (best == 0 || best_dist > 1e-4 * std::abs(poles[static_cast<std::size_t>(best - 1)])) return 0;
  if (mode_hz != nullptr)
    *mode_hz = pole_frequency(L, poles[static_cast<std::size_t>(best - 1)]) / (2.0 * 3.14159265358979323846);
  return best;
}

namespace {

// tau_cr of one delay model from the loop's boundary crossings (shared by every model of the loop).
CriticalDelayResult from_crossings(const LoopModel& L, bool stable_without_delay,
                                   const std::vector<BoundaryCrossing>& crossings, const DelayModel& method,
                                   double lambda, const CriticalDelayOptions& opt) {
  CriticalDelayResult res;
  res.method = method;
  res.lambda = lambda;
  if (!stable_without_delay) {
    res.unstable_without_delay = true;
    res.found = true;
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
  if (res.crossings.empty()) return res;

  const DelayCrossing& first = res.crossings.front();
  res.found = true;
  res.tau_cr_s = first.tau_s;
  res.omega_cr_rad_s = first.omega_rad_s;
  res.direction = first.direction;
  res.rate = first.rate;
  if (opt.trace_mode) {
    if (const auto origin = continue_root(L, method, first.sigma, first.tau_s, 0.0))
      res.critical_mode = inherent_mode_of(L, *origin, &res.critical_mode_hz);
  }
  return res;
}

bool stable(const LoopModel& L) {
  for (const cd& p : undelayed_poles(L))
    if (L.domain == Domain::continuous ? p.real() >= 0.0 : std::abs(p) >= 1.0) return false;
  return true;
}

}  // namespace

std::vector<CriticalDelayResult> critical_delays(const FrameMatrices& f, const std::vector<DelayModel>& methods,
                                                 double lambda, const CriticalDelayOptions& opt) {
  struct Loop {
    Domain domain;
    double dt;
    LoopModel model;
    bool stable;
    std::vector<BoundaryCrossing> crossings;
  };
  std::vector<Loop> loops;
  std::vector<CriticalDelayResult> out;
  out.reserve(methods.size());
  for (const DelayModel& m : methods) {
    const double dt = m.domain == Domain::discrete ? m.dt_s : 0.0;
    auto it = std::find_if(loops.begin(), loops.end(), [&](const Loop& l) { return l.domain == m.domain && l.dt == dt; });
    if (it == loops.end()) {
      LoopModel L = m.domain == Domain::continuous ? continuous_loop(f) : discrete_loop(f, dt, lambda);
      const bool st = stable(L);
      std::vector<BoundaryCrossing> xs = st ? boundary_crossings(L) : std::vector<BoundaryCrossing>{};
      loops.push_back({m.domain, dt, std::move(L), st, std::move(xs)});
      it = std::prev(loops.end());
    }
    out.push_back(from_crossings(it->model, it->stable, it->crossings, m, lambda, opt));
  }
  return out;
}

CriticalDelayResult critical_delay(const FrameMatrices& f, const DelayModel& method, double lambda,
                                   const CriticalDelayOptions& opt) {
  return critical_delays(f, {method}, lambda, opt).front();
}

}  // namespace rths::analysis
