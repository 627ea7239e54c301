// Property test of the discrete methods (issue 16): on seeded random 2-6 storey frames at w dt
// from 1e-6 to 0.5, discrete-exact's tau_cr lies between the last stable and the first unstable
// whole-sample delay of the Gui-lambda recurrence itself, and no method answers "none" for a loop
// that is unstable. A frame outside the verified range must be a refusal, never an answer.
//
// The reference is independent of LoopModel: it counts the recurrence's unstable roots.
// Gui-lambda with the floors' state q = [d; v] and a delay of k samples on the interface force
// (docs/theory.md, "Gui-lambda integration"):
//   a_n     = -M^-1 (K1 d_n + C1 v_n + U w_n),   w_n = Kr d_{n-k} + Cr v_{n-k} = L q_{n-k}
//   q_{n+1} = q_n + dt (G0 q_n + H w_n),         from v+ = v + dt alpha a, d+ = d + dt v + dt^2 alpha a.
// Its roots z solve det(z^k (x I - G0) - H L) = 0 with x = (z - 1)/dt, a polynomial of degree
// 2M (k + 1) in z. With G1 = G0 + H L, the undelayed loop, that is
//   z^(2Mk) det(x I - G1) (1 + (1 - z^-k) L (x I - G1)^-1 H)     (one interface, r = 1),
// so by the argument principle on |z| = 1
//   roots outside = (eigenvalues of G1 outside) - W,   W = winding of 1 - (z^-k - 1) L (xI - G1)^-1 H.
// At k = 0 the count is the undelayed recurrence's own eigenvalues. W needs fine samples only where
// |L (xI - G1)^-1 H| is large (a narrow band around the loop's resonances), so the count costs the
// same at k = 10 and k = 10^6; a dense eigen-solve of the (2M + k)-state recurrence could not reach
// w dt = 1e-6 (k ~ 10^5). G1, not G0: a tested column leaves G0 a rigid mode on the circle (x = 0).

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <complex>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "critical_delay.hpp"
#include "frame_matrices.hpp"

// CppUTest last: its leak-detecting operator new macro must not reach the standard headers.
#include <CppUTest/TestHarness.h>

using namespace rths::analysis;
using cdx = std::complex<double>;

namespace {

// The Gui-lambda recurrence of one frame, split at its one interface.
class GuiLambdaRecurrence {
 public:
  GuiLambdaRecurrence(const FrameMatrices& f, double dt, double lambda) : dt_(dt) {
    const Eigen::Index m = f.dofs();
    const Eigen::MatrixXd two_lm = 2.0 * lambda * f.M;
    const Eigen::MatrixXd alpha = (two_lm + lambda * dt * f.C + 2.0 * dt * dt * f.K).lu().solve(two_lm);
    const Eigen::MatrixXd minv = f.M.inverse();
    Eigen::MatrixXd inc(2 * m, m);  // q increment per unit a, over dt: [dt alpha; alpha]
    inc << dt * alpha, alpha;
    Eigen::MatrixXd kc(m, 2 * m);
    kc << f.K1, f.C1;
    Eigen::MatrixXd G0 = -inc * minv * kc;
    G0.block(0, m, m, m) += Eigen::MatrixXd::Identity(m, m);
    H_ = -inc * minv * f.U;
    L_.resize(1, 2 * m);
    L_ << f.Kr, f.Cr;
    G1_ = G0 + H_ * L_;
    Eigen::EigenSolver<Eigen::MatrixXd> es(G1_, false);
    for (Eigen::Index i = 0; i < es.eigenvalues().size(); ++i) {
      const cdx x = es.eigenvalues()(i);
      if (x.real() + 0.5 * dt * std::norm(x) >= 0.0) ++g1_outside_;  // |1 + dt x| >= 1
    }
  }

  // Roots of the k-sample loop on or outside |z| = 1; -1 if the count is not an integer (a root
  // on the circle to rounding).
  int unstable_roots(long k) const {
    const double dk = static_cast<double>(k);
    auto f = [&](double th) {
      const double hs = std::sin(0.5 * th);
      const cdx x = cdx(-2.0 * hs * hs, std::sin(th)) / dt_;  // (e^{j th} - 1)/dt, no cancellation
      const Eigen::MatrixXcd A = x * Eigen::MatrixXcd::Identity(G1_.rows(), G1_.cols()) - G1_.cast<cdx>();
      const cdx g = (L_.cast<cdx>() * A.partialPivLu().solve(H_.cast<cdx>()))(0, 0);
      const double ph = std::fmod(dk * th, 2.0 * std::numbers::pi), hp = std::sin(0.5 * ph);
      return 1.0 - cdx(-2.0 * hp * hp, -std::sin(ph)) * g;  // z^-k - 1, no 1 - cos
    };
    // Phase change over [0, pi] (the other half mirrors it): a geometric grid from far below the
    // slowest mode, each interval bisected until its two halves agree and each moves < 0.4 rad.
    const double th_lo = 1e-3 * slowest_theta();
    double total = 0.0;
    std::vector<double> grid{0.0};
    for (int i = 0; i <= 400; ++i) grid.push_back(th_lo * std::pow(std::numbers::pi / th_lo, i / 400.0));
    grid.back() = std::numbers::pi;
    cdx fa = f(0.0);
    for (std::size_t i = 1; i < grid.size(); ++i) {
      const cdx fb = f(grid[i]);
      total += phase_change(f, grid[i - 1], fa, grid[i], fb, 0);
      fa = fb;
    }
    const double w = total / std::numbers::pi;
    if (std::abs(w - std::round(w)) > 1e-6) return -1;
    return g1_outside_ - static_cast<int>(std::lround(w));
  }

 private:
  template <class F>
  double phase_change(const F& f, double a, cdx fa, double b, cdx fb, int depth) const {
    const double m = 0.5 * (a + b);
    const cdx fm = f(m);
    const double d1 = std::arg(fm / fa), d2 = std::arg(fb / fm), d = std::arg(fb / fa);
    if (depth > 60 || (std::abs(d1) < 0.4 && std::abs(d2) < 0.4 && std::abs(d1 + d2 - d) < 1e-9)) return d1 + d2;
    return phase_change(f, a, fa, m, fm, depth + 1) + phase_change(f, m, fm, b, fb, depth + 1);
  }

  double slowest_theta() const {
    Eigen::EigenSolver<Eigen::MatrixXd> es(G1_, false);
    double w = std::numeric_limits<double>::infinity();
    for (Eigen::Index i = 0; i < es.eigenvalues().size(); ++i) w = std::min(w, std::abs(es.eigenvalues()(i)));
    return std::min(w * dt_, 1.0);
  }

  double dt_;
  Eigen::MatrixXd G1_, H_, L_;
  int g1_outside_ = 0;
};

// A random shear frame of 2-6 stories with one interface story: its top block physical, or one
// tested column (a physical story whose floors are numerical: the actuator imposes the drift).
struct RandomFrame {
  std::vector<rths::model::Story> stories;
  double dt = 0.0;
};

RandomFrame random_frame(std::mt19937_64& rng) {
  using rths::model::Substructure;
  auto log_uniform = [&](double lo, double hi) {
    return std::exp(std::uniform_real_distribution<double>(std::log(lo), std::log(hi))(rng));
  };
  RandomFrame r;
  const int n = std::uniform_int_distribution<int>(2, 6)(rng);
  const bool column = std::uniform_int_distribution<int>(0, 2)(rng) == 0;
  const int first_physical = std::uniform_int_distribution<int>(column ? 0 : 1, n - 1)(rng);
  for (int i = 0; i < n; ++i) {
    const double m = log_uniform(0.2, 5.0), k = m * std::pow(2.0 * std::numbers::pi * log_uniform(0.5, 20.0), 2.0);
    const double zeta = log_uniform(0.01, 0.1);
    const bool physical = column ? i == first_physical : i >= first_physical;
    const Substructure s = physical ? Substructure::physical : Substructure::numerical;
    r.stories.push_back({m, k, 2.0 * zeta * std::sqrt(k * m), s, column ? Substructure::numerical : s});
  }
  const double w1 = natural_frequencies(assemble_frame(r.stories)).minCoeff();
  r.dt = log_uniform(1e-6, 0.5) / w1;
  return r;
}

std::string describe(const RandomFrame& r, int trial) {
  std::string s = "trial " + std::to_string(trial) + ", dt " + std::to_string(r.dt) + ":";
  for (const auto& st : r.stories)
    s += " (" + std::to_string(st.mass_kg) + " kg, " + std::to_string(st.stiffness_N_per_m) + " N/m, " +
         std::to_string(st.damping_Ns_per_m) + " Ns/m, " + (st.force_from == rths::model::Substructure::physical ? "P" : "N") +
         (st.mass_from == rths::model::Substructure::physical ? "P" : "N") + ")";
  return s;
}

}  // namespace

TEST_GROUP(PropertyDiscreteTauCr){};

// The reference itself, on the case issue 16 reported: 0.1 Hz stories at 1/2048 s are stable at
// 637 samples and unstable at 638 (spectral radius 0.99999995 and 1.0000000036).
TEST(PropertyDiscreteTauCr, TheRecurrenceCountFindsTheReportedSlowFrameUnstableFrom638Samples) {
  using rths::model::Substructure;
  const double k = std::pow(2.0 * std::numbers::pi * 0.1, 2.0), c = 2.0 * 0.044 * std::sqrt(k);
  const std::vector<rths::model::Story> s{{1.0, k, c, Substructure::numerical, Substructure::numerical},
                                          {1.0, k, c, Substructure::physical, Substructure::physical}};
  const double dt = 1.0 / 2048;
  const GuiLambdaRecurrence rec(assemble_frame(s), dt, 4.0);
  LONGS_EQUAL(0, rec.unstable_roots(0));
  LONGS_EQUAL(0, rec.unstable_roots(637));
  LONGS_EQUAL(2, rec.unstable_roots(638));  // a complex pair

  const CriticalDelayResult r =
      critical_delay(assemble_frame(s), DelayModel{Domain::discrete, DelayKind::exact, 1, dt}, 4.0);
  CHECK_TRUE(r.found);
  CHECK_TRUE(r.tau_cr_s > 637 * dt && r.tau_cr_s < 638 * dt);
}

TEST(PropertyDiscreteTauCr, EachDiscreteTauCrLiesBetweenTheLastStableAndTheFirstUnstableWholeSampleDelay) {
  std::mt19937_64 rng(20261218);
  const DelayModel exact{Domain::discrete, DelayKind::exact, 1, 0.0}, pade{Domain::discrete, DelayKind::pade, 1, 0.0};
  int checked = 0;
  double smallest_wdt = 1.0;
  for (int trial = 0; trial < 300; ++trial) {
    const RandomFrame fr = random_frame(rng);
    const FrameMatrices f = assemble_frame(fr.stories);
    DelayModel e = exact, p = pade;
    e.dt_s = p.dt_s = fr.dt;
    const std::vector<CriticalDelayResult> r = critical_delays(f, {e, p}, 4.0);
    const GuiLambdaRecurrence rec(f, fr.dt, 4.0);
    const std::string what = describe(fr, trial);

    const int at_zero = rec.unstable_roots(0);
    CHECK_TEXT(at_zero >= 0, what.c_str());
    CHECK_EQUAL_TEXT(at_zero > 0, r[0].unstable_without_delay, what.c_str());
    CHECK_EQUAL_TEXT(at_zero > 0, r[1].unstable_without_delay, what.c_str());
    if (at_zero > 0) continue;
    // Both methods see the same loop. Pade-1 may miss a crossing at w tau > pi, which it cannot
    // represent, and must then say so; it never finds one the exact delay does not.
    if (r[0].found && !r[1].found)
      CHECK_TEXT(r[1].reason.find("phase range of Pade-1") != std::string::npos, (what + ": " + r[1].reason).c_str());
    if (!r[0].found) CHECK_FALSE_TEXT(r[1].found, what.c_str());
    if (!r[0].found) {
      // "none" is a claim: stable at every whole-sample delay up to the searched limit.
      const long k_max = static_cast<long>(r[0].searched_tau_max_s / fr.dt);
      for (long k : {k_max / 4, k_max / 2, k_max}) LONGS_EQUAL_TEXT(0, rec.unstable_roots(k), what.c_str());
      continue;
    }
    const double samples = r[0].tau_cr_s / fr.dt;
    const long k_lo = static_cast<long>(std::floor(samples));
    if (samples - static_cast<double>(k_lo) < 1e-6 || static_cast<double>(k_lo + 1) - samples < 1e-6) continue;  // on a sample
    LONGS_EQUAL_TEXT(0, rec.unstable_roots(k_lo), what.c_str());
    // At the next sample the loop has two roots outside per destabilising crossing below it, less
    // two per stabilising one: usually 2, 0 when the unstable window closes between samples
    // (near Nyquist a window can be shorter than dt).
    int expected = 0;
    std::size_t below = 0;
    for (const DelayCrossing& c : r[0].crossings) {
      if (c.tau_s >= static_cast<double>(k_lo + 1) * fr.dt) break;
      ++below;
      expected += c.direction == CrossingDirection::destabilising ? 2 : c.direction == CrossingDirection::stabilising ? -2 : 0;
    }
    CHECK_TEXT(below < r[0].crossings.size() || below < kReportedCrossings, what.c_str());
    LONGS_EQUAL_TEXT(expected, rec.unstable_roots(k_lo + 1), what.c_str());
    if (r[1].found) CHECK_TEXT(r[1].tau_cr_s > 0.0, what.c_str());
    ++checked;
    const double wdt = r[0].omega_cr_rad_s * fr.dt;
    smallest_wdt = std::min(smallest_wdt, wdt);
  }
  // The seed must reach both ends of the range, not only the easy middle.
  CHECK_TRUE(checked >= 250);
  CHECK_TRUE(smallest_wdt < 1e-5);
}

// Below the verified w dt the answer is a refusal naming the time step, not "none".
TEST(PropertyDiscreteTauCr, ATimeStepBelowTheVerifiedRangeIsRefusedNotAnsweredNone) {
  using rths::model::Substructure;
  const double k = std::pow(2.0 * std::numbers::pi * 5.0, 2.0), c = 2.0 * 0.044 * std::sqrt(k);
  const std::vector<rths::model::Story> s{{1.0, k, c, Substructure::numerical, Substructure::numerical},
                                          {1.0, k, c, Substructure::physical, Substructure::physical}};
  const FrameMatrices f = assemble_frame(s);
  for (double dt : {1e-300, 1e-8, 2.0, 1e300}) {
    const std::string e = verified_range_error(f, {DelayModel{Domain::discrete, DelayKind::exact, 1, dt}});
    CHECK_TEXT(e.find("time step") != std::string::npos, e.c_str());
    CHECK_THROWS(std::invalid_argument,
                 critical_delay(f, DelayModel{Domain::discrete, DelayKind::pade, 1, dt}, 4.0));
  }
  CHECK_TRUE(verified_range_error(f, {DelayModel{Domain::discrete, DelayKind::exact, 1, 1e-7}}).empty());
  // The continuous methods take no dt.
  CHECK_TRUE(verified_range_error(f, {DelayModel{Domain::continuous, DelayKind::exact, 1, 0.0}}).empty());
}

// Beyond a mass ratio of 1e10 the continuous search loses the delay pole (tau_cr ~ 1e-10 s was
// reported as none): refused, naming both masses. 1e10 itself is answered.
TEST(PropertyDiscreteTauCr, AMassRatioBeyondTheVerifiedRangeIsRefused) {
  using rths::model::Substructure;
  auto frame = [](double m_num, double m_phys) {
    const double k = 1000.0;
    return std::vector<rths::model::Story>{
        {m_num, k, 2.0 * 0.05 * std::sqrt(k * m_num), Substructure::numerical, Substructure::numerical},
        {m_phys, k, 2.0 * 0.05 * std::sqrt(k * m_phys), Substructure::physical, Substructure::physical}};
  };
  const DelayModel ce{Domain::continuous, DelayKind::exact, 1, 0.0};
  const std::string e = verified_range_error(assemble_frame(frame(1e-6, 1e6)), {ce});
  CHECK_TEXT(e.find("1e-06 kg") != std::string::npos && e.find("1e+06 kg") != std::string::npos, e.c_str());
  CHECK_THROWS(std::invalid_argument, critical_delay(assemble_frame(frame(1e-6, 1e6)), ce, 4.0));
  CriticalDelayOptions no_trace;
  no_trace.trace_mode = false;
  const CriticalDelayResult r = critical_delay(assemble_frame(frame(1e-5, 1e5)), ce, 4.0, no_trace);
  CHECK_TRUE(r.found && r.tau_cr_s > 0.0 && r.tau_cr_s < 1e-6);
}
