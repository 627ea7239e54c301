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
  const Eigen::MatrixXcd G = local_interface_transfer(L, local_boundary_point(L, omega));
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
  // (1/dt^2) [Mt (z-1)^2 + dt C1 (z-1) + dt^2 K1 z] with z = 1 + dt x
  L.P2 = f.M + 0.5 * dt * f.C + (dt * dt / lambda) * f.K;
  L.P1 = f.C1 + dt * f.K1;
  L.P0 = f.K1;
  // (1/dt^2) [dt Cr (z-1) + dt^2 Kr z]
  L.R1 = f.Cr + dt * f.Kr;
  L.R0 = f.Kr;
  L.U = f.U;
  return L;
}

cd to_local(const LoopModel& L, cd sigma) {
  return L.domain == Domain::continuous ? sigma : (sigma - 1.0) / L.dt_s;
}

cd from_local(const LoopModel& L, cd x) { return L.domain == Domain::continuous ? x : 1.0 + L.dt_s * x; }

namespace {

// The z scale of the discrete polynomials: P(z) = dt^2 P(x).
double z_scale(const LoopModel& L) { return L.domain == Domain::continuous ? 1.0 : L.dt_s * L.dt_s; }

Eigen::MatrixXcd local_P(const LoopModel& L, cd x) {
  return L.P0.cast<cd>() + x * L.P1.cast<cd>() + (x * x) * L.P2.cast<cd>();
}

Eigen::MatrixXcd local_R(const LoopModel& L, cd x) { return L.R0.cast<cd>() + x * L.R1.cast<cd>(); }

}  // namespace

Eigen::MatrixXcd eval_P(const LoopModel& L, cd sigma) { return z_scale(L) * local_P(L, to_local(L, sigma)); }

Eigen::MatrixXcd eval_R(const LoopModel& L, cd sigma) { return z_scale(L) * local_R(L, to_local(L, sigma)); }

Eigen::MatrixXcd local_interface_transfer(const LoopModel& L, cd x) {
  const Eigen::MatrixXcd X = local_P(L, x).partialPivLu().solve(L.U.cast<cd>());
  return local_R(L, x) * X;
}

Eigen::MatrixXcd interface_transfer(const LoopModel& L, cd sigma) {
  return local_interface_transfer(L, to_local(L, sigma));
}

cd boundary_point(const LoopModel& L, double omega) {
  if (L.domain == Domain::continuous) return {0.0, omega};
  return std::polar(1.0, omega * L.dt_s);
}

cd local_boundary_point(const LoopModel& L, double omega) {
  if (L.domain == Domain::continuous) return {0.0, omega};
  // e^{j t} - 1 = -2 sin^2(t/2) + j sin t: no 1 - cos t.
  const double t = omega * L.dt_s, h = std::sin(0.5 * t);
  return cd(-2.0 * h * h, std::sin(t)) / L.dt_s;
}

double boundary_distance(const LoopModel& L, cd x) {
  if (L.domain == Domain::continuous) return x.real();
  return x.real() + 0.5 * L.dt_s * std::norm(x);
}

std::vector<cd> undelayed_local_poles(const LoopModel& L) {
  return polynomial_eigenvalues({L.P0 + L.U * L.R0, L.P1 + L.U * L.R1, L.P2});
}

std::vector<cd> undelayed_poles(const LoopModel& L) {
  std::vector<cd> poles = undelayed_local_poles(L);
  for (cd& p : poles) p = from_local(L, p);
  return poles;
}

bool undelayed_stable(const LoopModel& L) {
  for (const cd& x : undelayed_local_poles(L))
    if (!(boundary_distance(L, x) < 0.0)) return false;
  return true;
}

std::vector<cd> closed_loop_poles(const LoopModel& L, const DelayModel& d, double tau) {
  // det(P(x) D(x) + U R(x) N(x)) with h = N/D polynomial in the local variable x.
  std::vector<double> num, den;  // ascending powers of x
  if (d.kind == DelayKind::pade) {
    const std::vector<double> c = pade_denominator(d.pade_order);
    const int n = d.pade_order;
    num.assign(static_cast<std::size_t>(n) + 1, 0.0);
    den.assign(static_cast<std::size_t>(n) + 1, 0.0);
    // continuous: p(-s tau) / p(s tau). discrete: the bilinear s = (2/dt)(z-1)/(z+1) is
    // 2x / (2 + dt x); multiplied through by (2 + dt x)^n, term k is c_k (+-2 tau x)^k (2 + dt x)^(n-k).
    const bool discrete = d.domain == Domain::discrete;
    for (int k = 0; k <= n; ++k) {
      std::vector<double> poly{1.0};  // x^k (2 + dt x)^(n-k), or x^k
      auto mul = [&](double a0, double a1) {  // poly *= (a0 + a1 x)
        std::vector<double> out(poly.size() + 1, 0.0);
        for (std::size_t i = 0; i < poly.size(); ++i) {
          out[i] += a0 * poly[i];
          out[i + 1] += a1 * poly[i];
        }
        poly = out;
      };
      for (int i = 0; i < k; ++i) mul(0.0, 1.0);
      if (discrete)
        for (int i = k; i < n; ++i) mul(2.0, d.dt_s);
      const double t = c[static_cast<std::size_t>(k)] * std::pow(discrete ? 2.0 * tau : tau, k);
      for (std::size_t i = 0; i < poly.size(); ++i) {
        den[i] += t * poly[i];
        num[i] += (k % 2 ? -t : t) * poly[i];
      }
    }
  } else if (d.domain == Domain::discrete) {
    const double k = tau / d.dt_s;
    const double kr = std::round(k);
    if (std::abs(k - kr) > 1e-9 * std::max(1.0, k))
      throw std::invalid_argument("closed_loop_poles: discrete-exact needs a whole number of samples");
    // h = z^{-k}: det(z^k P(z) + U R(z)), in z (the local form of z^k has a leading dt^k that
    // underflows for long delays); the z coefficients are formed from the local ones.
    const double dt = L.dt_s;
    const Eigen::MatrixXd Pz2 = L.P2, Pz1 = -2.0 * L.P2 + dt * L.P1, Pz0 = L.P2 - dt * L.P1 + dt * dt * L.P0;
    const Eigen::MatrixXd Rz1 = dt * L.R1, Rz0 = dt * (dt * L.R0 - L.R1);
    const std::size_t ks = static_cast<std::size_t>(kr);
    std::vector<Eigen::MatrixXd> coeffs(std::max<std::size_t>(ks + 3, 2), Eigen::MatrixXd::Zero(L.dofs(), L.dofs()));
    coeffs[ks] += Pz0;
    coeffs[ks + 1] += Pz1;
    coeffs[ks + 2] += Pz2;
    coeffs[0] += L.U * Rz0;
    coeffs[1] += L.U * Rz1;
    return polynomial_eigenvalues(coeffs);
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
  std::vector<cd> poles = polynomial_eigenvalues(coeffs);
  for (cd& p : poles) p = from_local(L, p);
  return poles;
}

std::vector<BoundaryCrossing> boundary_crossings(const LoopModel& L) {
  const Eigen::Index n = L.dofs(), r = L.interfaces();
  const Eigen::MatrixXd Ir = Eigen::MatrixXd::Identity(r, r);
  const Eigen::Index N = 2 * r * n;
  // With sigma~ the mirror of sigma in the boundary (-s, or 1/z: x~ = -x / z), |mu| = 1 needs
  //   (I (x) P~(x)) xi = (R^(x) (x) U) eta,   (P(x) (x) I) eta = (U (x) R~(x)) xi,
  // where, cleared of 1/z by xi = z xi' (dt = 0 for the continuous loop):
  //   P~ = z^2 P(x~) = P0 + (2 dt P0 - P1) x + (P2 - dt P1 + dt^2 P0) x^2
  //   R~ = z R(x~)   = R0 + (dt R0 - R1) x,     R^ = z R(x) = R0 + (R1 + dt R0) x + dt R1 x^2.
  const double dt = L.domain == Domain::continuous ? 0.0 : L.dt_s;
  const Eigen::MatrixXd Pt[3] = {L.P0, 2.0 * dt * L.P0 - L.P1, L.P2 - dt * L.P1 + dt * dt * L.P0};
  const Eigen::MatrixXd Rt[2] = {L.R0, dt * L.R0 - L.R1};
  const Eigen::MatrixXd Rh[3] = {L.R0, L.R1 + dt * L.R0, dt * L.R1};
  const Eigen::MatrixXd* P[3] = {&L.P0, &L.P1, &L.P2};
  std::vector<Eigen::MatrixXd> c(3, Eigen::MatrixXd::Zero(N, N));
  auto put = [&](int k, Eigen::Index bi, Eigen::Index bj, const Eigen::MatrixXd& m) {
    c[static_cast<std::size_t>(k)].block(bi * r * n, bj * r * n, r * n, r * n) += m;
  };
  for (int k = 0; k < 3; ++k) {
    put(k, 0, 0, kron(Ir, Pt[k]));
    put(k, 0, 1, -kron(Rh[k], L.U));
    if (k < 2) put(k, 1, 0, -kron(L.U, Rt[k]));
    put(k, 1, 1, kron(*P[k], Ir));
  }

  const std::vector<cd> eig = polynomial_eigenvalues(c);
  const double omega_max =
      L.domain == Domain::discrete ? std::numbers::pi / L.dt_s : std::numeric_limits<double>::infinity();

  std::vector<double> candidates;
  for (const cd& e : eig) {
    // On the boundary: boundary_distance = 0 (|z| = 1), to the eigensolver's relative accuracy.
    if (e.imag() <= 0.0 || std::abs(boundary_distance(L, e)) > 1e-5 * std::abs(e)) continue;
    const double omega =
        L.domain == Domain::continuous ? e.imag() : std::atan2(dt * e.imag(), 1.0 + dt * e.real()) / dt;
    if (L.domain == Domain::discrete && omega <= 1e-9 * omega_max) continue;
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
