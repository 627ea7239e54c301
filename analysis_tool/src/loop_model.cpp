#include "loop_model.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "poly_eig.hpp"

namespace rths::analysis {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

// The mu of G(sigma(omega)) nearest the unit circle, and log|mu|.
struct NearestUnit {
  cd mu;
  double log_mod = 0.0;
};

NearestUnit nearest_unit_eigenvalue(const LoopModel& L, double omega) {
  const Eigen::MatrixXcd G = interface_transfer(L, boundary_point(L, omega));
  NearestUnit best{cd(0.0), std::numeric_limits<double>::infinity()};
  auto consider = [&](cd mu) {
    const double lm = std::log(std::abs(mu));
    if (std::abs(lm) < std::abs(best.log_mod)) best = {mu, lm};
  };
  if (G.rows() == 1) {
    consider(G(0, 0));
  } else {
    Eigen::ComplexEigenSolver<Eigen::MatrixXcd> es(G, false);
    for (Eigen::Index i = 0; i < es.eigenvalues().size(); ++i) consider(es.eigenvalues()(i));
  }
  return best;
}

// Chord-Newton on f(w) = log|mu(w)| from a candidate (already accurate to ~1e-10 from the
// eigenproblem): the derivative is taken once by central difference, then each iteration costs
// one evaluation of G. Stops at the rounding floor rather than a fixed tolerance, which the
// noise in log|mu| (~1e-14) may never meet.
bool refine_crossing(const LoopModel& L, double& omega, double omega_max) {
  const double h = 1e-7 * std::max(omega, 1e-3);
  const double df =
      (nearest_unit_eigenvalue(L, omega + h).log_mod - nearest_unit_eigenvalue(L, omega - h).log_mod) / (2.0 * h);
  double f = nearest_unit_eigenvalue(L, omega).log_mod;
  if (std::isfinite(df) && df != 0.0) {
    for (int it = 0; it < 12 && std::abs(f) > 1e-14; ++it) {
      const double step = std::clamp(-f / df, -0.05 * omega, 0.05 * omega);  // candidates are close
      const double next = omega + step;
      if (!(next > 0.0) || next > omega_max) return false;
      const double fn = nearest_unit_eigenvalue(L, next).log_mod;
      if (std::abs(fn) >= std::abs(f)) break;  // no more progress: at the noise floor
      omega = next;
      f = fn;
    }
  }
  return std::abs(f) < 1e-9;
}

}  // namespace

LoopModel continuous_loop(const FrameMatrices& f) {
  LoopModel L;
  L.domain = Domain::continuous;
  L.P0 = f.K1;
  L.P1 = f.C1;
  L.P2 = f.M;
  L.R0 = f.Kr;
  L.R1 = f.Cr;
  L.U = f.U;
  return L;
}

LoopModel discrete_loop(const FrameMatrices& f, double dt, double lambda) {
  LoopModel L;
  L.domain = Domain::discrete;
  L.dt_s = dt;
  L.lambda = lambda;
  const Eigen::MatrixXd Mt = f.M + 0.5 * dt * f.C + (dt * dt / lambda) * f.K;
  // Mt (z-1)^2 + dt C1 (z-1) + dt^2 K1 z, collected in powers of z.
  L.P2 = Mt;
  L.P1 = -2.0 * Mt + dt * f.C1 + dt * dt * f.K1;
  L.P0 = Mt - dt * f.C1;
  // dt Cr (z-1) + dt^2 Kr z
  L.R1 = dt * f.Cr + dt * dt * f.Kr;
  L.R0 = -dt * f.Cr;
  L.U = f.U;
  return L;
}

Eigen::MatrixXcd eval_P(const LoopModel& L, cd s) {
  return L.P0.cast<cd>() + s * L.P1.cast<cd>() + (s * s) * L.P2.cast<cd>();
}

Eigen::MatrixXcd eval_R(const LoopModel& L, cd s) { return L.R0.cast<cd>() + s * L.R1.cast<cd>(); }

Eigen::MatrixXcd interface_transfer(const LoopModel& L, cd s) {
  const Eigen::MatrixXcd X = eval_P(L, s).partialPivLu().solve(L.U.cast<cd>());
  return eval_R(L, s) * X;
}

cd boundary_point(const LoopModel& L, double omega) {
  if (L.domain == Domain::continuous) return {0.0, omega};
  return std::polar(1.0, omega * L.dt_s);
}

std::vector<cd> undelayed_poles(const LoopModel& L) {
  const Eigen::MatrixXd UR0 = L.U * L.R0, UR1 = L.U * L.R1;
  return polynomial_eigenvalues({L.P0 + UR0, L.P1 + UR1, L.P2});
}

std::vector<cd> closed_loop_poles(const LoopModel& L, const DelayModel& d, double tau) {
  // det(P(sigma) D(sigma) + U R(sigma) N(sigma)) with h = N/D polynomial in sigma.
  std::vector<double> num, den;  // ascending powers of sigma
  if (d.kind == DelayKind::pade) {
    const std::vector<double> c = pade_denominator(d.pade_order);
    const int n = d.pade_order;
    if (d.domain == Domain::continuous) {
      // p(-s tau) / p(s tau)
      num.resize(static_cast<std::size_t>(n) + 1);
      den.resize(static_cast<std::size_t>(n) + 1);
      for (int k = 0; k <= n; ++k) {
        const double t = c[static_cast<std::size_t>(k)] * std::pow(tau, k);
        den[static_cast<std::size_t>(k)] = t;
        num[static_cast<std::size_t>(k)] = (k % 2 ? -t : t);
      }
    } else {
      // s = (2/dt)(z-1)/(z+1): multiply through by (z+1)^n:
      // sum_k c_k (+-2 tau/dt)^k (z-1)^k (z+1)^(n-k)
      num.assign(static_cast<std::size_t>(n) + 1, 0.0);
      den.assign(static_cast<std::size_t>(n) + 1, 0.0);
      for (int k = 0; k <= n; ++k) {
        std::vector<double> poly{1.0};  // (z-1)^k (z+1)^(n-k)
        auto mul = [&](double a) {      // poly *= (z + a)
          std::vector<double> out(poly.size() + 1, 0.0);
          for (std::size_t i = 0; i < poly.size(); ++i) {
            out[i] += a * poly[i];
            out[i + 1] += poly[i];
          }
          poly = out;
        };
        for (int i = 0; i < k; ++i) mul(-1.0);
        for (int i = k; i < n; ++i) mul(1.0);
        const double t = c[static_cast<std::size_t>(k)] * std::pow(2.0 * tau / d.dt_s, k);
        for (std::size_t i = 0; i < poly.size(); ++i) {
          den[i] += t * poly[i];
          num[i] += (k % 2 ? -t : t) * poly[i];
        }
      }
    }
  } else if (d.domain == Domain::discrete) {
    const double k = tau / d.dt_s;
    const double kr = std::round(k);
    if (std::abs(k - kr) > 1e-9 * std::max(1.0, k))
      throw std::invalid_argument("closed_loop_poles: discrete-exact needs a whole number of samples");
    const std::size_t ks = static_cast<std::size_t>(kr);
    num = {1.0};
    den.assign(ks + 1, 0.0);
    den[ks] = 1.0;  // h = 1 / z^k
  } else {
    throw std::invalid_argument("closed_loop_poles: the exact continuous delay has infinitely many poles");
  }

  const Eigen::MatrixXd UR0 = L.U * L.R0, UR1 = L.U * L.R1;
  const std::size_t deg = std::max(num.size() + 1, den.size() + 2);
  std::vector<Eigen::MatrixXd> coeffs(deg, Eigen::MatrixXd::Zero(L.dofs(), L.dofs()));
  const Eigen::MatrixXd* P[3] = {&L.P0, &L.P1, &L.P2};
  for (std::size_t i = 0; i < den.size(); ++i)
    for (std::size_t j = 0; j < 3; ++j) coeffs[i + j] += den[i] * *P[j];
  for (std::size_t i = 0; i < num.size(); ++i) {
    coeffs[i] += num[i] * UR0;
    coeffs[i + 1] += num[i] * UR1;
  }
  while (coeffs.size() > 2 && coeffs.back().norm() == 0.0) coeffs.pop_back();
  return polynomial_eigenvalues(coeffs);
}

std::vector<BoundaryCrossing> boundary_crossings(const LoopModel& L) {
  const Eigen::Index n = L.dofs(), r = L.interfaces();
  const Eigen::MatrixXd Ir = Eigen::MatrixXd::Identity(r, r);
  const Eigen::Index N = 2 * r * n;
  // Unknowns [xi; eta]:  (I (x) P(sigma~)) xi = (R(sigma) (x) U) eta,  (P(sigma) (x) I) eta = (U (x) R(sigma~)) xi.
  std::vector<Eigen::MatrixXd> c(3, Eigen::MatrixXd::Zero(N, N));
  auto put = [&](int k, Eigen::Index bi, Eigen::Index bj, const Eigen::MatrixXd& m) {
    c[static_cast<std::size_t>(k)].block(bi * r * n, bj * r * n, r * n, r * n) += m;
  };
  if (L.domain == Domain::continuous) {  // sigma~ = -s
    put(0, 0, 0, kron(Ir, L.P0));
    put(1, 0, 0, -kron(Ir, L.P1));
    put(2, 0, 0, kron(Ir, L.P2));
    put(0, 0, 1, -kron(L.R0, L.U));
    put(1, 0, 1, -kron(L.R1, L.U));
    put(0, 1, 0, -kron(L.U, L.R0));
    put(1, 1, 0, kron(L.U, L.R1));
  } else {  // sigma~ = 1/z; first row times z with xi = z xi', second row uses z R(1/z)
    put(0, 0, 0, kron(Ir, L.P2));
    put(1, 0, 0, kron(Ir, L.P1));
    put(2, 0, 0, kron(Ir, L.P0));
    put(1, 0, 1, -kron(L.R0, L.U));
    put(2, 0, 1, -kron(L.R1, L.U));
    put(0, 1, 0, -kron(L.U, L.R1));
    put(1, 1, 0, -kron(L.U, L.R0));
  }
  put(0, 1, 1, kron(L.P0, Ir));
  put(1, 1, 1, kron(L.P1, Ir));
  put(2, 1, 1, kron(L.P2, Ir));

  const std::vector<cd> eig = polynomial_eigenvalues(c);
  const double omega_max =
      L.domain == Domain::discrete ? std::numbers::pi / L.dt_s : std::numeric_limits<double>::infinity();

  std::vector<double> candidates;
  for (const cd& e : eig) {
    double omega = 0.0;
    if (L.domain == Domain::continuous) {
      if (e.imag() <= 0.0 || std::abs(e.real()) > 1e-5 * std::abs(e)) continue;
      omega = e.imag();
    } else {
      if (e.imag() < 0.0 || std::abs(std::abs(e) - 1.0) > 1e-5) continue;
      omega = std::arg(e) / L.dt_s;
      if (omega <= 1e-9 * omega_max) continue;
    }
    candidates.push_back(omega);
  }
  std::vector<double> refined;
  for (double omega : candidates)
    if (refine_crossing(L, omega, omega_max)) refined.push_back(omega);
  std::sort(refined.begin(), refined.end());

  std::vector<BoundaryCrossing> out;
  for (double omega : refined) {
    if (!out.empty() && std::abs(out.back().omega - omega) < 1e-8 * omega) continue;  // duplicate
    BoundaryCrossing x;
    x.omega = omega;
    x.sigma = boundary_point(L, omega);
    x.mu = nearest_unit_eigenvalue(L, omega).mu;
    // det(I + h G) = 0  =>  h = -1/mu = e^{-j phi}
    double phi = -std::arg(-1.0 / x.mu);
    if (phi < 0.0) phi += kTwoPi;
    x.phase = phi;
    out.push_back(x);
  }
  return out;
}

}  // namespace rths::analysis
