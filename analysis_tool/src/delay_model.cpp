#include "delay_model.hpp"

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <array>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace rths::analysis {
namespace {

using cd = std::complex<double>;
constexpr double kTwoPi = 2.0 * std::numbers::pi;

// Roots of p_n, computed once per order (companion matrix of a degree <= 6 polynomial). Fixed-size
// storage: the table lives for the whole program and never touches the heap after start-up.
struct PadeRoots {
  std::array<cd, kMaxPadeOrder> root{};
  int count = 0;
};

const PadeRoots& pade_roots(int order) {
  static const std::array<PadeRoots, kMaxPadeOrder + 1> table = [] {
    std::array<PadeRoots, kMaxPadeOrder + 1> t{};
    for (int n = 1; n <= kMaxPadeOrder; ++n) {
      const std::vector<double> c = pade_denominator(n);
      Eigen::MatrixXd comp = Eigen::MatrixXd::Zero(n, n);
      for (int i = 1; i < n; ++i) comp(i, i - 1) = 1.0;
      for (int i = 0; i < n; ++i) comp(i, n - 1) = -c[static_cast<std::size_t>(i)] / c[static_cast<std::size_t>(n)];
      Eigen::EigenSolver<Eigen::MatrixXd> es(comp, false);
      PadeRoots& r = t[static_cast<std::size_t>(n)];
      for (int i = 0; i < n; ++i) r.root[static_cast<std::size_t>(i)] = es.eigenvalues()(i);
      r.count = n;
    }
    return t;
  }();
  return table.at(static_cast<std::size_t>(order));
}

// 2 arg p_n(j x), unwrapped: each root a + j b has a < 0, so arg(j x - root) stays in (-pi/2, pi/2).
double pade_phase(int order, double x) {
  double sum = 0.0;
  const PadeRoots& roots = pade_roots(order);
  for (int i = 0; i < roots.count; ++i) {
    const cd r = roots.root[static_cast<std::size_t>(i)];
    sum += std::atan2(x - r.imag(), -r.real());
  }
  return 2.0 * sum;
}

// x >= 0 with pade_phase(order, x) == target, for 0 < target < n pi.
double solve_pade_phase(int order, double target) {
  double lo = 0.0, hi = 1.0;
  while (pade_phase(order, hi) < target) hi *= 2.0;
  for (int it = 0; it < 200 && hi - lo > 1e-15 * hi; ++it) {
    const double mid = 0.5 * (lo + hi);
    (pade_phase(order, mid) < target ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

cd polyval(const std::vector<double>& c, cd x) {
  cd acc = 0.0;
  for (auto it = c.rbegin(); it != c.rend(); ++it) acc = acc * x + *it;
  return acc;
}

cd polyder(const std::vector<double>& c, cd x) {
  cd acc = 0.0;
  for (std::size_t k = c.size(); k-- > 1;) acc = acc * x + static_cast<double>(k) * c[k];
  return acc;
}

void check_order(int order) {
  if (order < 1 || order > kMaxPadeOrder)
    throw std::invalid_argument("Pade order must be 1.." + std::to_string(kMaxPadeOrder));
}

}  // namespace

std::string DelayModel::method_name() const {
  return std::string(domain == Domain::continuous ? "continuous-" : "discrete-") +
         (kind == DelayKind::exact ? "exact" : "pade");
}

std::vector<double> pade_denominator(int order) {
  check_order(order);
  // c_k = (2n-k)! n! / ((2n)! k! (n-k)!), built by the ratio c_{k+1}/c_k = (n-k) / ((2n-k) (k+1)).
  std::vector<double> c(static_cast<std::size_t>(order) + 1);
  c[0] = 1.0;
  for (int k = 0; k < order; ++k)
    c[static_cast<std::size_t>(k) + 1] =
        c[static_cast<std::size_t>(k)] * (order - k) / (static_cast<double>(2 * order - k) * (k + 1));
  return c;
}

cd pade_allpass(int order, cd x) {
  const std::vector<double> c = pade_denominator(order);
  return polyval(c, -x) / polyval(c, x);
}

DelayValue evaluate_delay(const DelayModel& m, cd sigma, double tau) {
  DelayValue v;
  if (m.kind == DelayKind::exact) {
    if (m.domain == Domain::continuous) {
      v.h = std::exp(-sigma * tau);
      v.dh_dsigma = -tau * v.h;
      v.dh_dtau = -sigma * v.h;
    } else {  // z^{-tau/dt}
      const cd logz = std::log(sigma);
      v.h = std::exp(-(tau / m.dt_s) * logz);
      v.dh_dsigma = -(tau / m.dt_s) * v.h / sigma;
      v.dh_dtau = -(logz / m.dt_s) * v.h;
    }
    return v;
  }
  check_order(m.pade_order);
  const std::vector<double> c = pade_denominator(m.pade_order);
  // hhat(x) = p(-x)/p(x); hhat'(x) = -(p'(-x) p(x) + p(-x) p'(x)) / p(x)^2
  auto hhat = [&](cd x, cd& dh) {
    const cd px = polyval(c, x), pmx = polyval(c, -x);
    dh = -(polyder(c, -x) * px + pmx * polyder(c, x)) / (px * px);
    return pmx / px;
  };
  cd dh;
  if (m.domain == Domain::continuous) {
    v.h = hhat(sigma * tau, dh);
    v.dh_dsigma = tau * dh;
    v.dh_dtau = sigma * dh;
  } else {
    const cd w = (2.0 / m.dt_s) * (sigma - 1.0) / (sigma + 1.0);  // bilinear s(z)
    const cd dw = (2.0 / m.dt_s) * 2.0 / ((sigma + 1.0) * (sigma + 1.0));
    v.h = hhat(w * tau, dh);
    v.dh_dsigma = dh * tau * dw;
    v.dh_dtau = dh * w;
  }
  return v;
}

std::vector<double> delays_for_phase(const DelayModel& m, double omega, double phi, double tau_max) {
  std::vector<double> out;
  if (!(omega > 0.0)) return out;
  phi = std::fmod(phi, kTwoPi);
  if (phi < 0.0) phi += kTwoPi;

  if (m.kind == DelayKind::exact) {  // continuous and band-limited discrete alike: phase = w tau
    for (int k = 0;; ++k) {
      const double tau = (phi + kTwoPi * k) / omega;
      if (tau > tau_max) break;
      if (tau > 0.0) out.push_back(tau);
    }
    return out;
  }

  check_order(m.pade_order);
  double w = omega;
  if (m.domain == Domain::discrete) {
    const double half = 0.5 * omega * m.dt_s;
    if (half >= 0.5 * std::numbers::pi * (1.0 - 1e-12)) return out;  // Nyquist: h is +-1 for every tau
    w = (2.0 / m.dt_s) * std::tan(half);
  }
  const double span = m.pade_order * std::numbers::pi;  // the phase range of Pade-n
  for (int k = 0;; ++k) {
    const double target = phi + kTwoPi * k;
    if (target >= span) break;
    if (target <= 0.0) continue;
    const double tau = solve_pade_phase(m.pade_order, target) / w;
    if (tau > tau_max) break;
    out.push_back(tau);
  }
  return out;
}

}  // namespace rths::analysis
