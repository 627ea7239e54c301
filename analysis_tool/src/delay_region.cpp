#include "delay_region.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "methods.hpp"
#include "plot.hpp"
#include "rths/limit/limit_artifact.hpp"

namespace rths::analysis {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kTwoPi = 2.0 * std::numbers::pi;

LoopModel loop_for(const FrameMatrices& f, const DelayModel& m, double lambda) {
  return m.domain == Domain::continuous ? continuous_loop(f) : discrete_loop(f, m.dt_s, lambda);
}

// (theta1, theta2) of one branch (0: +, 1: -) for det = A + B h1 + C h2 + D h1 h2 = 0 with
// |h1| = |h2| = 1, each in (-pi, pi]: the formula of the header for (a, b, c) = (B, C, D) / A;
// false when there is none.
bool phase_pair_of(cd A, cd B, cd C, cd D, int branch, double& theta1, double& theta2) {
  if (std::abs(A) == 0.0) return false;
  const cd a = B / A, b = C / A, c = D / A;
  const cd v = a - c * std::conj(b);
  const double K = 1.0 + std::norm(a) - std::norm(b) - std::norm(c), av = std::abs(v);
  if (!(av > 0.0) || std::abs(K) > 2.0 * av) return false;
  const double spread = std::acos(std::clamp(-K / (2.0 * av), -1.0, 1.0));
  theta1 = std::remainder(std::arg(v) + (branch == 0 ? spread : -spread), kTwoPi);
  const cd h1 = std::polar(1.0, -theta1);
  const cd den = b + h1 * c;
  if (std::abs(den) == 0.0) return false;
  theta2 = -std::arg(-(1.0 + h1 * a) / den);  // |h2| = 1 up to rounding; h2 = e^{-j theta2}
  return true;
}

// The phase pair of `branch` at w for a loop with two interfaces; false outside the crossing set.
bool phase_pair(const LoopModel& L, double omega, int branch, double& theta1, double& theta2) {
  const Eigen::MatrixXcd G = local_interface_transfer(L, local_boundary_point(L, omega));
  return phase_pair_of(1.0, G(0, 0), G(1, 1), G(0, 0) * G(1, 1) - G(0, 1) * G(1, 0), branch, theta1, theta2);
}

// The multiple of 2 pi that brings `raw` nearest `near`.
double unwrap_near(double raw, double near) { return raw + kTwoPi * std::round((near - raw) / kTwoPi); }

// The band the crossing set is searched in.
void frequency_band(const LoopModel& L, double& lo, double& hi) {
  double smallest = std::numeric_limits<double>::infinity(), largest = 0.0;
  for (const cd& p : undelayed_local_poles(L)) {
    const double m = std::abs(p);
    if (m > 0.0) smallest = std::min(smallest, m), largest = std::max(largest, m);
  }
  if (!std::isfinite(smallest)) smallest = 1.0, largest = 1.0;
  lo = 1e-3 * smallest;
  hi = 30.0 * largest;
  if (L.domain == Domain::discrete) hi = std::min(hi, kPi / L.dt_s * (1.0 - 1e-9));
}

// Bisection in w on [w0, w1] for F(w) = tau2 cos a - tau1 sin a = 0 on one branch and k pair,
// the phases unwrapped towards the segment's; the crossing point, or nothing if a phase left the
// crossing set inside the segment.
std::optional<RegionPoint> refine_on_segment(const LoopModel& L, int branch, double w0, double w1, double t10, double t11,
                                             double t20, double t21, double k1, double k2, double alpha) {
  const double ca = std::cos(alpha), sa = std::sin(alpha);
  auto eval = [&](double w, double& tau1, double& tau2) {
    double r1 = 0.0, r2 = 0.0;
    if (!phase_pair(L, w, branch, r1, r2)) return false;
    const double f = (w - w0) / (w1 - w0);
    const double th1 = unwrap_near(r1, t10 + f * (t11 - t10)), th2 = unwrap_near(r2, t20 + f * (t21 - t20));
    tau1 = (th1 + kTwoPi * k1) / w;
    tau2 = (th2 + kTwoPi * k2) / w;
    return true;
  };
  double a = w0, b = w1, ta1 = (t10 + kTwoPi * k1) / w0, ta2 = (t20 + kTwoPi * k2) / w0;
  double fa = ta2 * ca - ta1 * sa;
  double m1 = ta1, m2 = ta2;
  for (int it = 0; it < 100 && b - a > 1e-15 * b; ++it) {
    const double m = 0.5 * (a + b);
    if (!eval(m, m1, m2)) return std::nullopt;
    const double fm = m2 * ca - m1 * sa;
    if ((fm < 0.0) == (fa < 0.0)) a = m, fa = fm;
    else b = m;
  }
  const double w = 0.5 * (a + b);
  if (!eval(w, m1, m2)) return std::nullopt;
  RegionPoint p;
  p.alpha_rad = alpha;
  // On the ray exactly: the radius from the point, the components from the angle.
  const double rho = m1 * ca + m2 * sa;
  if (!(rho > 0.0)) return std::nullopt;
  p.tau1_s = alpha == 0.5 * kPi ? 0.0 : rho * ca;
  p.tau2_s = alpha == 0.0 ? 0.0 : rho * sa;
  p.omega_rad_s = w;
  return p;
}

// det(I + H G) at (w, rho) on the ray u = (cos a, sin a), scaled by 1 + |G|^2.
cd ray_residual(const LoopModel& L, double w, double rho, double ca, double sa) {
  const Eigen::MatrixXcd G = local_interface_transfer(L, local_boundary_point(L, w));
  const cd h1 = std::polar(1.0, -w * rho * ca), h2 = std::polar(1.0, -w * rho * sa);
  const cd d = (1.0 + h1 * G(0, 0)) * (1.0 + h2 * G(1, 1)) - h1 * h2 * G(0, 1) * G(1, 0);
  return d / (1.0 + G.squaredNorm());
}

// Newton on det(I + H G) = 0 in (w, rho) for a point the bisection found: the phases from
// acos lose digits near an end of the crossing set (~1e-6 relative), the determinant does not.
// Keeps the point unless Newton makes the residual smaller.
void polish(const LoopModel& L, RegionPoint& p) {
  const double ca = std::cos(p.alpha_rad), sa = std::sin(p.alpha_rad);
  double w = p.omega_rad_s, rho = std::hypot(p.tau1_s, p.tau2_s);
  cd g = ray_residual(L, w, rho, ca, sa);
  for (int it = 0; it < 8 && std::abs(g) > 1e-15; ++it) {
    const double hw = 1e-7 * w, hr = 1e-7 * rho;
    const cd gw = (ray_residual(L, w + hw, rho, ca, sa) - ray_residual(L, w - hw, rho, ca, sa)) / (2.0 * hw);
    const cd gr = (ray_residual(L, w, rho + hr, ca, sa) - ray_residual(L, w, rho - hr, ca, sa)) / (2.0 * hr);
    Eigen::Matrix2d J;
    J << gw.real(), gr.real(), gw.imag(), gr.imag();
    const Eigen::Vector2d step = J.fullPivLu().solve(Eigen::Vector2d(-g.real(), -g.imag()));
    if (!step.allFinite()) break;
    const double wn = w + step(0), rn = rho + step(1);
    if (!(wn > 0.0) || !(rn > 0.0)) break;
    const cd gn = ray_residual(L, wn, rn, ca, sa);
    if (!(std::abs(gn) < std::abs(g))) break;
    w = wn, rho = rn, g = gn;
  }
  p.omega_rad_s = w;
  p.tau1_s = p.alpha_rad == 0.5 * kPi ? 0.0 : rho * ca;
  p.tau2_s = p.alpha_rad == 0.0 ? 0.0 : rho * sa;
}

// The k range of one phase over a segment: every k that puts (theta + 2 pi k) / w in
// [0, rho_max] at one end or the other.
void k_range(double th0, double th1, double w0, double w1, double rho_max, long& kmin, long& kmax) {
  kmin = static_cast<long>(std::ceil(-std::max(th0, th1) / kTwoPi - 1e-12));
  kmax = static_cast<long>(std::floor((rho_max * std::max(w0, w1) - std::min(th0, th1)) / kTwoPi));
}

double wrapped(double theta) { return theta - kTwoPi * std::floor(theta / kTwoPi); }

void check_two_interfaces(const FrameMatrices& f) {
  if (f.interfaces() != 2)
    throw std::invalid_argument("region needs a frame with two actuators (two interface stories); this one has " +
                                std::to_string(f.interfaces()) + (f.interfaces() == 1 ? ": its tau_cr is critical-delay's" : ""));
}

// Midpoints inserted until no segment turns a phase by more than kMaxPhaseStep, nor moves a
// delay (theta / w) by more than the resolution asked for: the phases
// change like sqrt(w - w_end) near an end of the crossing set, where the log grid alone draws the
// curve as a chord a ray could cross twice (and the sign test would miss both).
constexpr double kMaxPhaseStep = 0.02;

CrossingCurve refined(const LoopModel& L, const CrossingCurve& c, double tau_resolution_s) {
  CrossingCurve out;
  auto push = [&](double w, double t1, double t2, int br) {
    out.omega_rad_s.push_back(w);
    out.theta1_rad.push_back(t1);
    out.theta2_rad.push_back(t2);
    out.branch.push_back(br);
  };
  // Appends the points strictly inside (w0, w1) on branch `br`, then the caller appends w1.
  auto split = [&](auto&& self, double w0, double a0, double b0, double w1, double a1, double b1, int br, int depth) -> void {
    const double step = std::min(kMaxPhaseStep, tau_resolution_s * std::min(w0, w1));
    if (depth >= 24 || std::max(std::abs(a1 - a0), std::abs(b1 - b0)) <= step) return;
    const double wm = 0.5 * (w0 + w1);
    double r1 = 0.0, r2 = 0.0;
    if (!phase_pair(L, wm, br, r1, r2)) return;
    const double am = unwrap_near(r1, 0.5 * (a0 + a1)), bm = unwrap_near(r2, 0.5 * (b0 + b1));
    self(self, w0, a0, b0, wm, am, bm, br, depth + 1);
    push(wm, am, bm, br);
    self(self, wm, am, bm, w1, a1, b1, br, depth + 1);
  };
  for (std::size_t i = 0; i < c.omega_rad_s.size(); ++i) {
    if (i > 0) {
      const int br = c.branch[i - 1] >= 0 ? c.branch[i - 1] : c.branch[i];
      if (br >= 0)
        split(split, c.omega_rad_s[i - 1], c.theta1_rad[i - 1], c.theta2_rad[i - 1], c.omega_rad_s[i], c.theta1_rad[i], c.theta2_rad[i], br, 0);
    }
    push(c.omega_rad_s[i], c.theta1_rad[i], c.theta2_rad[i], c.branch[i]);
  }
  return out;
}

}  // namespace

FrameMatrices with_interface_undelayed(const FrameMatrices& f, int j) {
  FrameMatrices g = f;
  g.K1 += f.U.col(j) * f.Kr.row(j);
  g.C1 += f.U.col(j) * f.Cr.row(j);
  const int r = f.interfaces();
  Eigen::MatrixXd U(f.dofs(), r - 1), Kr(r - 1, f.dofs()), Cr(r - 1, f.dofs());
  std::vector<int> stories;
  for (int i = 0, n = 0; i < r; ++i) {
    if (i == j) continue;
    U.col(n) = f.U.col(i);
    Kr.row(n) = f.Kr.row(i);
    Cr.row(n) = f.Cr.row(i);
    stories.push_back(f.interface_stories[static_cast<std::size_t>(i)]);
    ++n;
  }
  g.U = U;
  g.Kr = Kr;
  g.Cr = Cr;
  g.K2 = U * Kr;
  g.C2 = U * Cr;
  g.interface_stories = stories;
  return g;
}

std::vector<CrossingCurve> crossing_curves(const LoopModel& L, int frequencies, double tau_resolution_s) {
  double lo = 0.0, hi = 0.0;
  frequency_band(L, lo, hi);
  const int n = std::max(frequencies, 64);
  auto grid = [&](int i) { return lo * std::pow(hi / lo, static_cast<double>(i) / (n - 1)); };
  auto inside = [&](double w) {
    double t1 = 0.0, t2 = 0.0;
    return phase_pair(L, w, 0, t1, t2);
  };
  // An end of an interval between an outside point and an inside one, by bisection: the inside
  // end, where the curves are within ~1e-8 rad of each other.
  auto edge = [&](double out, double in) {
    for (int it = 0; it < 200 && std::abs(in - out) > 1e-15 * in; ++it) {
      const double m = 0.5 * (out + in);
      (inside(m) ? in : out) = m;
    }
    return in;
  };
  std::vector<CrossingCurve> out;
  int i = 0;
  while (i < n) {
    if (!inside(grid(i))) {
      ++i;
      continue;
    }
    const int first = i;
    while (i < n && inside(grid(i))) ++i;
    const int last = i - 1;
    const bool left_end = first > 0, right_end = i < n;
    std::vector<double> ws;
    if (left_end) ws.push_back(edge(grid(first - 1), grid(first)));
    for (int k = first; k <= last; ++k) ws.push_back(grid(k));
    if (right_end) ws.push_back(edge(grid(last + 1), grid(last)));
    // The + branch up, the - branch down: one closed curve when both ends are ends of the set,
    // else (the band cut it) two open ones.
    CrossingCurve cur;
    auto add = [&](double w, int br, int tag) {
      double t1 = 0.0, t2 = 0.0;
      if (!phase_pair(L, w, br, t1, t2)) return;
      if (!cur.omega_rad_s.empty()) t1 = unwrap_near(t1, cur.theta1_rad.back()), t2 = unwrap_near(t2, cur.theta2_rad.back());
      cur.omega_rad_s.push_back(w);
      cur.theta1_rad.push_back(t1);
      cur.theta2_rad.push_back(t2);
      cur.branch.push_back(tag);
    };
    auto flush = [&] {
      if (cur.omega_rad_s.size() >= 2) out.push_back(refined(L, cur, tau_resolution_s));
      cur = {};
    };
    for (std::size_t k = 0; k < ws.size(); ++k) {
      const bool end = (k == 0 && left_end) || (k + 1 == ws.size() && right_end);
      add(ws[k], 0, end ? -1 : 0);
    }
    if (!right_end) flush();
    for (std::size_t k = ws.size(); k-- > 0;) {
      const bool end = (k == 0 && left_end) || (k + 1 == ws.size() && right_end);
      if (end && k + 1 == ws.size() && right_end) continue;  // the joint, already there
      add(ws[k], 1, end ? -1 : 1);
    }
    flush();
  }
  return out;
}

std::optional<RegionPoint> first_crossing_on_ray(const LoopModel& L, const std::vector<CrossingCurve>& curves,
                                                 double alpha, double rho_max) {
  const double ca = std::cos(alpha), sa = std::sin(alpha);
  struct Candidate {
    double rho;
    int branch;
    std::size_t seg, b;
    long k1, k2;
  };
  std::vector<Candidate> cands;
  for (std::size_t b = 0; b < curves.size(); ++b) {
    const CrossingCurve& br = curves[b];
    for (std::size_t s = 0; s + 1 < br.omega_rad_s.size(); ++s) {
      const int sign = br.branch[s] >= 0 ? br.branch[s] : br.branch[s + 1];
      if (sign < 0) continue;
      const double w0 = br.omega_rad_s[s], w1 = br.omega_rad_s[s + 1];
      const double a0 = br.theta1_rad[s], a1 = br.theta1_rad[s + 1], b0 = br.theta2_rad[s], b1 = br.theta2_rad[s + 1];
      long k1lo = 0, k1hi = 0, k2lo = 0, k2hi = 0;
      k_range(a0, a1, w0, w1, rho_max, k1lo, k1hi);
      k_range(b0, b1, w0, w1, rho_max, k2lo, k2hi);
      for (long k1 = k1lo; k1 <= k1hi; ++k1)
        for (long k2 = k2lo; k2 <= k2hi; ++k2) {
          const double x0 = (a0 + kTwoPi * k1) / w0, y0 = (b0 + kTwoPi * k2) / w0;
          const double x1 = (a1 + kTwoPi * k1) / w1, y1 = (b1 + kTwoPi * k2) / w1;
          const double f0 = y0 * ca - x0 * sa, f1 = y1 * ca - x1 * sa;
          if ((f0 < 0.0) == (f1 < 0.0) && f0 != 0.0) continue;
          const double u = f0 == f1 ? 0.0 : f0 / (f0 - f1);
          const double rho = (x0 + u * (x1 - x0)) * ca + (y0 + u * (y1 - y0)) * sa;
          if (rho > 0.0 && rho <= rho_max) cands.push_back({rho, sign, s, b, k1, k2});
        }
    }
  }
  std::sort(cands.begin(), cands.end(), [](const Candidate& x, const Candidate& y) { return x.rho < y.rho; });
  std::optional<RegionPoint> best;
  for (const Candidate& c : cands) {
    if (best && c.rho > 1.05 * std::hypot(best->tau1_s, best->tau2_s)) break;
    const CrossingCurve& br = curves[c.b];
    const auto p = refine_on_segment(L, c.branch, br.omega_rad_s[c.seg], br.omega_rad_s[c.seg + 1], br.theta1_rad[c.seg],
                                     br.theta1_rad[c.seg + 1], br.theta2_rad[c.seg], br.theta2_rad[c.seg + 1],
                                     static_cast<double>(c.k1), static_cast<double>(c.k2), alpha);
    if (p && (!best || std::hypot(p->tau1_s, p->tau2_s) < std::hypot(best->tau1_s, best->tau2_s))) best = p;
  }
  if (best) polish(L, *best);
  return best;
}

std::optional<RegionBox> largest_box(const LoopModel& L, const std::vector<CrossingCurve>& curves, const Eigen::Vector2d& d) {
  // t(w) = max_j theta_j / (w d_j), the phases wrapped to [0, 2 pi): its minimum over each branch
  // on the grid, then refined on a finer grid around it (t jumps where a phase wraps, so no
  // derivative-based search).
  auto t_of = [&](double w, double th1, double th2) {
    const double p1 = th1 - kTwoPi * std::floor(th1 / kTwoPi), p2 = th2 - kTwoPi * std::floor(th2 / kTwoPi);
    return std::max(p1 / (w * d(0)), p2 / (w * d(1)));
  };
  std::optional<RegionBox> best;
  double best_t = std::numeric_limits<double>::infinity();
  for (const CrossingCurve& br : curves) {
    std::size_t arg = 0;
    double tmin = std::numeric_limits<double>::infinity(), wbest = 0.0;
    for (std::size_t i = 0; i < br.omega_rad_s.size(); ++i) {
      const double t = t_of(br.omega_rad_s[i], br.theta1_rad[i], br.theta2_rad[i]);
      if (t < tmin) tmin = t, arg = i, wbest = br.omega_rad_s[i];
    }
    // Zoom into the segments on either side of the smallest sample, each on its own branch.
    for (const std::size_t s : {arg > 0 ? arg - 1 : arg, arg}) {
      if (s + 1 >= br.omega_rad_s.size()) continue;
      const int sign = br.branch[s] >= 0 ? br.branch[s] : br.branch[s + 1];
      if (sign < 0) continue;
      double lo = std::min(br.omega_rad_s[s], br.omega_rad_s[s + 1]), hi = std::max(br.omega_rad_s[s], br.omega_rad_s[s + 1]);
      double wz = wbest;
      for (int level = 0; level < 8; ++level) {
        const int n = 32;
        for (int i = 0; i <= n; ++i) {
          const double w = lo + (hi - lo) * i / n;
          double t1 = 0.0, t2 = 0.0;
          if (!phase_pair(L, w, sign, t1, t2)) continue;
          const double t = t_of(w, t1, t2);
          if (t < tmin) tmin = t, wbest = wz = w;
        }
        const double span = (hi - lo) / n;
        lo = std::max(lo, wz - span);
        hi = std::min(hi, wz + span);
      }
    }
    if (tmin < best_t) {
      best_t = tmin;
      best = RegionBox{d, tmin * d, wbest};
    }
  }
  return best;
}

DelayRegion delay_region(const FrameModel& model, const DelayModel& method, double lambda, const std::vector<Eigen::Vector2d>& directions,
                         const RegionOptions& opt) {
  if (method.kind != DelayKind::exact)
    throw std::invalid_argument("region is traced for the exact delay (--method continuous-exact or discrete-exact), not " +
                                method.method_name());
  const FrameMatrices f = assemble_frame(model.stories);
  check_two_interfaces(f);
  for (const Eigen::Vector2d& d : directions)
    if (!(d(0) > 0.0) || !(d(1) > 0.0) || !std::isfinite(d(0)) || !std::isfinite(d(1)))
      throw std::invalid_argument("--direction must be two positive numbers D1,D2 (a box's shape)");
  DelayRegion r;
  r.method = method;
  r.lambda = lambda;
  for (int s : f.interface_stories) r.interface_stories.push_back(s + 1);
  const LoopModel L = loop_for(f, method, lambda);
  if (!undelayed_stable(L)) throw std::invalid_argument("the loop is unstable without delay: it has no stable region of delays");
  r.equal = critical_delay(f, method, lambda);
  // Each intercept from the frame with the other actuator undelayed: one actuator's tau_cr.
  for (int j = 0; j < 2; ++j) r.alone.push_back(critical_delay(with_interface_undelayed(f, 1 - j), method, lambda));
  double largest = r.equal.found ? r.equal.tau_cr_s * std::sqrt(2.0) : 0.0;
  for (const CriticalDelayResult& a : r.alone)
    if (a.found) largest = std::max(largest, a.tau_cr_s);
  r.tau_max_s = opt.tau_max_s > 0.0 ? opt.tau_max_s : (largest > 0.0 ? 3.0 * largest : 1.0);
  r.curves = crossing_curves(L, opt.frequencies, r.tau_max_s / 1000.0);
  const int rays = std::max(opt.rays, 3);
  for (int i = 0; i < rays; ++i) {
    const double alpha = i == rays - 1 ? 0.5 * kPi : 0.5 * kPi * i / (rays - 1);
    const auto p = first_crossing_on_ray(L, r.curves, alpha, r.tau_max_s);
    if (p) r.boundary.push_back(*p);
    else ++r.open_rays;
  }
  for (const Eigen::Vector2d& d : directions)
    if (const auto b = largest_box(L, r.curves, d)) r.boxes.push_back(*b);
  return r;
}

std::optional<BoxAlong> largest_box_along(const LoopModel& L, const Eigen::VectorXd& d, int frequencies, int phase_steps) {
  const int r = L.interfaces();
  const int others = r - 2;
  double lo = 0.0, hi = 0.0;
  frequency_band(L, lo, hi);
  const int n = std::max(frequencies, 64);
  const int P = std::max(phase_steps, 4);
  long combos = 1;
  for (int k = 0; k < others; ++k) combos *= P;
  // t at (w, fixed phases): both branches, the wrapped phases; infinity without a crossing.
  Eigen::MatrixXcd Hd(r, r);
  auto t_at = [&](double w, const Eigen::VectorXd& fixed, const Eigen::MatrixXcd& G) {
    // det(I + H G) with h1, h2 in {0, 1}: the affine coefficients.
    auto det_with = [&](cd h1, cd h2) {
      Hd = Eigen::MatrixXcd::Identity(r, r);
      const cd hs[2] = {h1, h2};
      for (int j = 0; j < r; ++j) {
        const cd h = j < 2 ? hs[j] : std::polar(1.0, -fixed(j - 2));
        Hd.row(j) += h * G.row(j);
      }
      return Hd.determinant();
    };
    const cd A = det_with(0.0, 0.0), B = det_with(1.0, 0.0) - A, C = det_with(0.0, 1.0) - A;
    const cd D = det_with(1.0, 1.0) - A - B - C;
    double best = std::numeric_limits<double>::infinity();
    for (int branch = 0; branch < 2; ++branch) {
      double t1 = 0.0, t2 = 0.0;
      if (!phase_pair_of(A, B, C, D, branch, t1, t2)) continue;
      double t = std::max(wrapped(t1) / (w * d(0)), wrapped(t2) / (w * d(1)));
      for (int j = 0; j < others; ++j) t = std::max(t, fixed(j) / (w * d(j + 2)));
      best = std::min(best, t);
    }
    return best;
  };
  Eigen::VectorXd fixed(others), best_fixed(others);
  double best_t = std::numeric_limits<double>::infinity(), best_w = 0.0;
  int best_i = -1;
  auto grid_w = [&](int i) { return lo * std::pow(hi / lo, static_cast<double>(i) / (n - 1)); };
  auto fixed_of = [&](long c, Eigen::VectorXd& out) {
    long rest = c;
    for (int k = 0; k < others; ++k) out(k) = kTwoPi * static_cast<double>(rest % P) / P, rest /= P;
  };
  // Whether the phases fixed leave a crossing at w; t there (infinity when none).
  auto t_fresh = [&](double w, const Eigen::VectorXd& ph) {
    return t_at(w, ph, local_interface_transfer(L, local_boundary_point(L, w)));
  };
  // Near an end of the crossing set the phases change like sqrt(w - w_end) and the smallest t is
  // often at the end itself, between two grid points: each end is found by bisection.
  std::vector<char> was_inside(static_cast<std::size_t>(combos), 0);
  for (int i = 0; i < n; ++i) {
    const double w = grid_w(i);
    const Eigen::MatrixXcd G = local_interface_transfer(L, local_boundary_point(L, w));
    for (long c = 0; c < combos; ++c) {
      fixed_of(c, fixed);
      const double t = t_at(w, fixed, G);
      const bool in = std::isfinite(t);
      if (t < best_t) best_t = t, best_w = w, best_fixed = fixed, best_i = i;
      if (i > 0 && in != static_cast<bool>(was_inside[static_cast<std::size_t>(c)])) {
        double a = grid_w(i - 1), b = w;  // outside at one end, inside at the other
        if (!in) std::swap(a, b);
        for (int it = 0; it < 60 && std::abs(b - a) > 1e-14 * b; ++it) {
          const double mid = 0.5 * (a + b);
          (std::isfinite(t_fresh(mid, fixed)) ? b : a) = mid;
        }
        const double te = t_fresh(b, fixed);
        if (te < best_t) best_t = te, best_w = b, best_fixed = fixed, best_i = i;
      }
      was_inside[static_cast<std::size_t>(c)] = in;
    }
  }
  if (best_i < 0) return std::nullopt;
  // Zoom: the frequency between the neighbouring grid points, each fixed phase within a step.
  double w_lo = lo * std::pow(hi / lo, static_cast<double>(std::max(best_i - 1, 0)) / (n - 1));
  double w_hi = lo * std::pow(hi / lo, static_cast<double>(std::min(best_i + 1, n - 1)) / (n - 1));
  double span = kTwoPi / P;
  for (int level = 0; level < 10; ++level) {
    const int m = 12;
    const Eigen::VectorXd centre = best_fixed;
    const double c_w = best_w;
    long zoom = 1;
    for (int k = 0; k < others; ++k) zoom *= (m + 1);
    // Evenly, and clustered (quadratically) at both ends, where an end of the crossing set may
    // lie and the phases change like a square root.
    for (int iw = 0; iw <= 3 * m; ++iw) {
      const double x = static_cast<double>(iw % (m + 1)) / m;
      const double u = iw <= m ? x : iw <= 2 * m + 1 ? x * x : 1.0 - x * x;
      const double w = w_lo + (w_hi - w_lo) * u;
      const Eigen::MatrixXcd G = local_interface_transfer(L, local_boundary_point(L, w));
      for (long c = 0; c < zoom; ++c) {
        long rest = c;
        for (int k = 0; k < others; ++k) {
          fixed(k) = std::clamp(centre(k) + span * (static_cast<double>(rest % (m + 1)) / m - 0.5), 0.0, kTwoPi);
          rest /= (m + 1);
        }
        const double t = t_at(w, fixed, G);
        if (t < best_t) best_t = t, best_w = w, best_fixed = fixed;
      }
    }
    const double step_w = (w_hi - w_lo) / m;
    w_lo = std::max(lo, c_w - step_w);
    w_hi = std::min(hi, c_w + step_w);
    if (best_w != c_w) w_lo = std::max(lo, best_w - step_w), w_hi = std::min(hi, best_w + step_w);
    span *= 2.0 / m;
  }
  return BoxAlong{d, best_t * d, best_w};
}

ActuatorBoxes actuator_boxes(const FrameModel& model, const DelayModel& method, double lambda, const std::vector<Eigen::VectorXd>& directions) {
  if (method.kind != DelayKind::exact)
    throw std::invalid_argument("region is traced for the exact delay (--method continuous-exact or discrete-exact), not " +
                                method.method_name());
  const FrameMatrices f = assemble_frame(model.stories);
  const int r = f.interfaces();
  if (r < 3) throw std::invalid_argument(std::string("actuator_boxes is for three or more actuators; this frame has ") + std::to_string(r));
  if (r > limit::kMaxActuators)
    throw std::invalid_argument(std::string("region takes at most ") + std::to_string(limit::kMaxActuators) + " actuators; this frame has " + std::to_string(r));
  for (const Eigen::VectorXd& d : directions)
    if (d.size() != r || !(d.minCoeff() > 0.0) || !d.allFinite())
      throw std::invalid_argument(std::string("--direction must be ") + std::to_string(r) + " positive numbers D1,...,D" + std::to_string(r) +
                                  " for this frame's " + std::to_string(r) + " actuators");
  ActuatorBoxes b;
  b.method = method;
  for (int s : f.interface_stories) b.interface_stories.push_back(s + 1);
  const LoopModel L = loop_for(f, method, lambda);
  if (!undelayed_stable(L)) throw std::invalid_argument("the loop is unstable without delay: it has no stable region of delays");
  b.equal = critical_delay(f, method, lambda);
  for (int j = 0; j < r; ++j) {
    // Every other actuator undelayed, from the highest index down (the columns shift).
    FrameMatrices one = f;
    for (int k = r - 1; k >= 0; --k)
      if (k != j) one = with_interface_undelayed(one, k);
    b.alone.push_back(critical_delay(one, method, lambda));
  }
  b.phase_steps = r == 3 ? 360 : 72;
  for (const Eigen::VectorXd& d : directions)
    if (const auto box = largest_box_along(L, d, 4000, b.phase_steps)) b.boxes.push_back(*box);
  return b;
}

nlohmann::json boxes_document(const FrameModel& model, const ActuatorBoxes& b) {
  nlohmann::json j = provenance_json("rths-analyze", &model);
  j["method"] = b.method.method_name();
  j["dt_s"] = b.method.domain == Domain::discrete ? nlohmann::json(b.method.dt_s) : nlohmann::json(nullptr);
  nlohmann::json acts = nlohmann::json::array();
  for (std::size_t i = 0; i < b.alone.size(); ++i)
    acts.push_back({{"actuator", i + 1},
                    {"interface_story", b.interface_stories[i]},
                    {"tau_cr_alone_s", b.alone[i].found ? nlohmann::json(b.alone[i].tau_cr_s) : nlohmann::json(nullptr)},
                    {"omega_cr_alone_rad_s", b.alone[i].found ? nlohmann::json(b.alone[i].omega_cr_rad_s) : nlohmann::json(nullptr)}});
  j["actuators"] = acts;
  j["equal_delays"] = result_to_json(b.equal);
  j["phase_steps"] = b.phase_steps;
  nlohmann::json boxes = nlohmann::json::array();
  for (const BoxAlong& x : b.boxes)
    boxes.push_back({{"direction", std::vector<double>(x.direction.data(), x.direction.data() + x.direction.size())},
                     {"tau_s", std::vector<double>(x.corner_s.data(), x.corner_s.data() + x.corner_s.size())},
                     {"omega_rad_s", x.omega_rad_s}});
  j["boxes"] = boxes;
  return j;
}

std::string boxes_table(const FrameModel& model, const ActuatorBoxes& b) {
  std::ostringstream out;
  char line[256];
  out << model.name << ": the largest boxes of " << b.alone.size() << " actuators' delays (" << b.method.method_name()
      << "; the other phases sampled " << b.phase_steps << " per turn)\n";
  for (std::size_t i = 0; i < b.alone.size(); ++i) {
    if (b.alone[i].found)
      std::snprintf(line, sizeof line, "  actuator %zu (story %d) alone, the others undelayed: tau_cr %.4f ms at %.3f rad/s\n", i + 1,
                    b.interface_stories[i], b.alone[i].tau_cr_s * 1e3, b.alone[i].omega_cr_rad_s);
    else
      std::snprintf(line, sizeof line, "  actuator %zu (story %d) alone: %s\n", i + 1, b.interface_stories[i], b.alone[i].reason.c_str());
    out << line;
  }
  if (b.equal.found) {
    std::snprintf(line, sizeof line, "  all delays equal: tau_cr %.4f ms at %.3f rad/s\n", b.equal.tau_cr_s * 1e3, b.equal.omega_cr_rad_s);
    out << line;
  }
  for (const BoxAlong& x : b.boxes) {
    std::string dir, corner;
    for (Eigen::Index j = 0; j < x.direction.size(); ++j) {
      dir += std::string(j ? ", " : "") + gp_number(x.direction(j), 6);
      corner += std::string(j ? ", " : "") + gp_number(x.corner_s(j) * 1e3, 6);
    }
    std::snprintf(line, sizeof line, "  largest box along (%s): each delay below (%s) ms (stopped at %.3f rad/s)\n", dir.c_str(), corner.c_str(),
                  x.omega_rad_s);
    out << line;
  }
  return out.str();
}

nlohmann::json region_document(const FrameModel& model, const DelayRegion& r) {
  nlohmann::json j = provenance_json("rths-analyze", &model);
  j["method"] = r.method.method_name();
  j["dt_s"] = r.method.domain == Domain::discrete ? nlohmann::json(r.method.dt_s) : nlohmann::json(nullptr);
  nlohmann::json acts = nlohmann::json::array();
  for (std::size_t i = 0; i < r.alone.size(); ++i) {
    const CriticalDelayResult& a = r.alone[i];
    acts.push_back({{"actuator", i + 1},
                    {"interface_story", r.interface_stories[i]},
                    {"tau_cr_alone_s", a.found ? nlohmann::json(a.tau_cr_s) : nlohmann::json(nullptr)},
                    {"omega_cr_alone_rad_s", a.found ? nlohmann::json(a.omega_cr_rad_s) : nlohmann::json(nullptr)}});
  }
  j["actuators"] = acts;
  j["equal_delays"] = result_to_json(r.equal);
  auto intercept = [&](bool first) -> nlohmann::json {
    if (r.boundary.empty()) return nullptr;
    const RegionPoint& p = first ? r.boundary.front() : r.boundary.back();
    if (first ? p.alpha_rad != 0.0 : p.alpha_rad != 0.5 * kPi) return nullptr;
    return first ? p.tau1_s : p.tau2_s;
  };
  j["intercepts"] = {{"tau1_s", intercept(true)}, {"tau2_s", intercept(false)}};
  j["tau_max_s"] = r.tau_max_s;
  j["boundary_points"] = r.boundary.size();
  j["open_rays"] = r.open_rays;
  nlohmann::json boxes = nlohmann::json::array();
  for (const RegionBox& b : r.boxes)
    boxes.push_back({{"direction", {b.direction(0), b.direction(1)}}, {"tau_s", {b.corner_s(0), b.corner_s(1)}}, {"omega_rad_s", b.omega_rad_s}});
  j["boxes"] = boxes;
  return j;
}

std::string region_table(const FrameModel& model, const DelayRegion& r) {
  std::ostringstream out;
  char line[256];
  out << model.name << ": the stable region of two actuators' delays (" << r.method.method_name() << ")\n";
  for (std::size_t i = 0; i < r.alone.size(); ++i) {
    const CriticalDelayResult& a = r.alone[i];
    if (a.found)
      std::snprintf(line, sizeof line, "  actuator %zu (story %d) alone, the other undelayed: tau_cr %.4f ms at %.3f rad/s\n", i + 1,
                    r.interface_stories[i], a.tau_cr_s * 1e3, a.omega_cr_rad_s);
    else
      std::snprintf(line, sizeof line, "  actuator %zu (story %d) alone: %s\n", i + 1, r.interface_stories[i], a.reason.c_str());
    out << line;
  }
  if (r.equal.found) {
    std::snprintf(line, sizeof line, "  equal delays: tau_cr %.4f ms at %.3f rad/s\n", r.equal.tau_cr_s * 1e3, r.equal.omega_cr_rad_s);
    out << line;
  }
  std::snprintf(line, sizeof line, "  boundary: %zu points on rays from 0 to 90 degrees (%d without a crossing within %.3f ms)\n",
                r.boundary.size(), r.open_rays, r.tau_max_s * 1e3);
  out << line;
  for (const RegionBox& b : r.boxes) {
    std::snprintf(line, sizeof line, "  largest box along (%g, %g): tau1 <= %.4f ms, tau2 <= %.4f ms (stopped at %.3f rad/s)\n",
                  b.direction(0), b.direction(1), b.corner_s(0) * 1e3, b.corner_s(1) * 1e3, b.omega_rad_s);
    out << line;
  }
  return out.str();
}

OutputFiles region_outputs(const FrameModel& model, const DelayRegion& r) {
  OutputFiles files;
  std::ostringstream csv;
  csv.precision(12);
  csv << "tau1_s,tau2_s\n";
  for (const RegionPoint& p : r.boundary) csv << p.tau1_s << ',' << p.tau2_s << "\n";
  files.emplace_back("region_boundary.csv", csv.str());
  // The crossing curves inside the plot's square (one block per branch and k pair, gnuplot's
  // blank-line separated data).
  const double extent = r.boundary.empty() ? r.tau_max_s : 1.3 * [&] {
    double m = 0.0;
    for (const RegionPoint& p : r.boundary) m = std::max({m, p.tau1_s, p.tau2_s});
    return m;
  }();
  std::ostringstream curves, dat;
  curves.precision(10);
  curves << "branch,k1,k2,omega_rad_s,tau1_s,tau2_s\n";
  dat.precision(8);
  for (std::size_t b = 0; b < r.curves.size(); ++b) {
    const CrossingCurve& br = r.curves[b];
    for (long k1 = -2; k1 <= 40; ++k1)
      for (long k2 = -2; k2 <= 40; ++k2) {
        bool open = false;
        for (std::size_t i = 0; i < br.omega_rad_s.size(); ++i) {
          const double w = br.omega_rad_s[i];
          const double t1 = (br.theta1_rad[i] + kTwoPi * k1) / w, t2 = (br.theta2_rad[i] + kTwoPi * k2) / w;
          if (t1 < 0.0 || t2 < 0.0 || t1 > extent || t2 > extent) {
            if (open) dat << "\n";
            open = false;
            continue;
          }
          curves << b << ',' << k1 << ',' << k2 << ',' << w << ',' << t1 << ',' << t2 << "\n";
          dat << t1 * 1e3 << ' ' << t2 * 1e3 << "\n";
          open = true;
        }
        if (open) dat << "\n";
      }
  }
  files.emplace_back("region_curves.csv", curves.str());
  files.emplace_back("region.json", region_document(model, r).dump(2) + "\n");
  if (r.boundary.empty()) return files;
  files.emplace_back("region_curves.dat", dat.str());
  std::ostringstream bnd, marks;
  bnd.precision(8);
  bnd << "0 0\n";
  for (const RegionPoint& p : r.boundary) bnd << p.tau1_s * 1e3 << ' ' << p.tau2_s * 1e3 << "\n";
  bnd << "0 0\n";
  files.emplace_back("region_boundary.dat", bnd.str());
  std::string body = "set size ratio -1\nset grid\nset key below left Left reverse maxrows 3 width -2\n";
  body += "set xlabel " + gp_quote("tau_1: delay of actuator 1 (story " + std::to_string(r.interface_stories[0]) + ") [ms]") + "\n";
  body += "set ylabel " + gp_quote("tau_2: delay of actuator 2 (story " + std::to_string(r.interface_stories[1]) + ") [ms]") + "\n";
  body += "set xrange [0:" + gp_number(extent * 1e3, 6) + "]\nset yrange [0:" + gp_number(extent * 1e3, 6) + "]\n";
  body += "set title " + gp_quote(model.name + ": stable delays of two actuators (" + r.method.method_name() + ")") + "\n";
  int obj = 1;
  for (const RegionBox& b : r.boxes) {
    body += "set object " + std::to_string(obj++) + " rect from 0,0 to " + gp_number(b.corner_s(0) * 1e3, 8) + "," +
            gp_number(b.corner_s(1) * 1e3, 8) + " fillstyle empty border lc rgb '#d62728' lw 2 dt 2\n";
    body += "set label " + gp_quote(std::string("(") + gp_number(b.corner_s(0) * 1e3, 4) + ", " + gp_number(b.corner_s(1) * 1e3, 4) + ") ms") + " at " +
            gp_number(b.corner_s(0) * 1e3, 8) + "," + gp_number(b.corner_s(1) * 1e3, 8) + " left offset 0.4,0.7 tc rgb '#d62728' font ',10'\n";
  }
  std::string plot = "plot 'region_boundary.dat' using 1:2 with filledcurves closed fc rgb '#2ca02c' fs transparent solid 0.18 "
                     "noborder title 'stable (from the origin)', \\\n"
                     "  'region_curves.dat' using 1:2 with lines lc rgb '#9a9a9a' lw 1 title 'crossing curves (a root on the boundary)', \\\n"
                     "  'region_boundary.dat' using 1:2 with lines lc rgb '#1f77b4' lw 2.5 title 'boundary of the stable region'";
  if (r.equal.found) {
    marks << r.equal.tau_cr_s * 1e3 << ' ' << r.equal.tau_cr_s * 1e3 << "\n";
    files.emplace_back("region_equal.dat", marks.str());
    plot += ", \\\n  'region_equal.dat' using 1:2 with points pt 7 ps 1.4 lc rgb 'black' title " +
            gp_quote("equal delays: tau_cr " + gp_number(r.equal.tau_cr_s * 1e3, 4) + " ms");
  }
  if (!r.boxes.empty()) plot += ", \\\n  NaN with lines lc rgb '#d62728' lw 2 dt 2 title 'largest box along each --direction'";
  files.emplace_back("region.gp", gp_png_and_svg("region", 860, 960, 12, body + plot + "\n"));
  return files;
}

std::vector<std::string> region_plot_scripts() { return {"region.gp"}; }

}  // namespace rths::analysis
