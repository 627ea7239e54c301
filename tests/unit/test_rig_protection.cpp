// The protections that guard the rig rather than the tau_cr promise (docs/safety.md), in rig mode
// on the paper model at dt = 1/2048 s: an over-compensated loop that chatters at the Nyquist rate
// trips `instability` within milliseconds with no command outside the envelope ever sent, and may
// not arm with the interlock on (no limit certifies it); and no stable run trips in any
// compensation mode, each with the limit of its own loop.
// Everything is read back from the history rths-sim writes (EmulationResult::csv).

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "emulation.hpp"
#include "excitation.hpp"
#include "limit_command.hpp"
#include "paths.hpp"
#include "rig_emulator.hpp"

#include <CppUTest/TestHarness.h>

using namespace rths;

namespace {

constexpr double kDt = 1.0 / 2048;

analysis::FrameModel paper_model() {
  analysis::FrameModel m = analysis::load_model_file(test::source_path("examples/paper_2dof.toml"));
  m.integration.dt_s = kDt;
  return m;
}

// El Centro N-S at 0.5 g, its first `seconds` (the whole record for 0).
sim::GroundMotion el_centro(double seconds = 0.0) {
  sim::GroundMotion g =
      sim::scale_to_pga(sim::read_ground_motion_csv(test::data_path("ground_motions/elcentro_1940_ns_chopra.csv")), 0.5);
  if (seconds > 0.0) g.accel_mps2.resize(static_cast<std::size_t>(seconds / g.dt_s) + 1);
  return g;
}

// One column of the history CSV, by its header name.
std::vector<double> column(const std::string& csv, const std::string& name) {
  std::istringstream in(csv);
  std::string line, cell;
  std::getline(in, line);
  std::istringstream header(line);
  int index = -1;
  for (int i = 0; std::getline(header, cell, ','); ++i)
    if (cell == name) index = i;
  CHECK_TEXT(index >= 0, ("no column " + name).c_str());
  std::vector<double> out;
  while (std::getline(in, line)) {
    std::istringstream row(line);
    for (int i = 0; std::getline(row, cell, ','); ++i)
      if (i == index) out.push_back(std::stod(cell));
  }
  return out;
}

// The chatter's onset: the first tick of the first run of four consecutive sign changes of the
// command's increment (a smooth command changes direction once per half period, not every tick).
double chatter_onset_s(const std::vector<double>& t, const std::vector<double>& c) {
  int run = 0;
  for (std::size_t k = 2; k < c.size(); ++k) {
    const bool flip = (c[k] - c[k - 1]) * (c[k - 1] - c[k - 2]) < 0.0;
    run = flip ? run + 1 : 0;
    if (run == 4) return t[k - 4];
  }
  return -1.0;
}

// Every protection but the stroke limit out of the way: the loop as it would run without them.
void unprotected(control::ControllerConfig& c) {
  c.envelope.velocity_mps = 1e12;
  c.envelope.acceleration_mps2 = 1e12;
  c.instability.floor_m = 1e12;
  c.interlock = false;
}

sim::EmulationRequest rig_request(const sim::GroundMotion& ground, double delay_s, control::CompensationMode mode,
                                  int order) {
  sim::EmulationRequest req;
  req.model = paper_model();
  req.mode = sim::EmulationMode::rig;
  req.ground = ground;
  req.delay_s = delay_s;
  req.controller.compensation = mode;
  req.controller.polynomial_order = order;
  req.controller.compensated_delay_s = delay_s;
  req.controller.envelope.stroke_m = 1.0;  // rths-sim's default, so that a divergence shows
  req.controller.force_limit_N = 1e7;
  return req;
}

// The limit (1 ms margin) of the loop rig_request(..., tau, mode, order) runs: the pure-delay one
// without compensation, else the rig loop's around the nominal delay tau. None when the analysis
// finds that loop unstable at tau (LimitBuildError): no controller may arm with it.
std::optional<limit::LimitArtifact> limit_for(double tau_s, control::CompensationMode mode, int order) {
  if (mode == control::CompensationMode::none) return analysis::build_limit(paper_model(), kDt, 0.001, 1).artifact;
  analysis::RigLoop loop;
  loop.rates.tick_s = kDt;
  loop.compensation = model::normalised({mode, order, tau_s});
  try {
    return analysis::build_rig_loop_limit(paper_model(), loop, tau_s, 0.001, tau_s + 0.02).artifact;
  } catch (const analysis::LimitBuildError&) {
    return std::nullopt;
  }
}

}  // namespace

TEST_GROUP(RigProtection){};

// The runs: poly:3 at 8 ms and poly:2 at 16 ms (El Centro 0.5 g). Unprotected, each
// chatters at the Nyquist rate until the stroke limit. No limit certifies either loop (the rig-loop
// analysis finds it unstable at its nominal delay), and the pure-delay limit does not arm a
// compensated controller: with the interlock on, neither may start. With the interlock off the
// instability detector trips within 10 ms of the chatter's onset, and every command sent stays
// within the stroke, the velocity and the acceleration limit and within 1.5 x the no-delay peak
// of the floor it drives; the measured displacement stays inside the stroke.
TEST(RigProtection, OverCompensationChatterTripsInstabilityAndNothingOutsideTheEnvelopeIsSent) {
  const sim::GroundMotion ground = el_centro(1.0);
  const limit::LimitArtifact plain = analysis::build_limit(paper_model(), kDt, 0.001, 1).artifact;
  struct Case {
    double delay_s;
    int order;
  };
  for (const Case k : {Case{0.008, 3}, Case{0.016, 2}}) {
    sim::EmulationRequest req = rig_request(ground, k.delay_s, control::CompensationMode::polynomial, k.order);
    unprotected(req.controller);
    const sim::EmulationResult free_run = sim::emulate(req);
    CHECK_TRUE(free_run.error.empty());
    const std::vector<double> t = column(free_run.csv, "time_s");
    const double onset = chatter_onset_s(t, column(free_run.csv, "command1_m"));
    CHECK_TRUE(onset > 0.0);
    const double no_delay_peak = free_run.summary["no_delay_peak_abs_disp_m"][0].get<double>();
    STRCMP_EQUAL("stroke_limit", free_run.summary["trip_reason"].get<std::string>().c_str());  // it would run away

    CHECK_FALSE(limit_for(k.delay_s, control::CompensationMode::polynomial, k.order).has_value());
    sim::EmulationRequest armed = rig_request(ground, k.delay_s, control::CompensationMode::polynomial, k.order);
    armed.limit = plain;
    const sim::EmulationResult refused = sim::emulate(armed);
    CHECK_TEXT(refused.error.find(limit::describe(limit::ArmCheck::compensation_mismatch)) != std::string::npos,
               refused.error.c_str());

    {
      const bool interlock = false;
      sim::EmulationRequest p = rig_request(ground, k.delay_s, control::CompensationMode::polynomial, k.order);
      p.controller.interlock = interlock;
      const sim::EmulationResult r = sim::emulate(p);
      CHECK_TRUE(r.error.empty());
      STRCMP_EQUAL("instability", r.summary["trip_reason"].get<std::string>().c_str());
      const double trip = r.summary["trip_time_s"].get<double>();
      CHECK_TEXT(trip <= onset + 0.010, ("tripped at " + std::to_string(trip) + " s, onset " + std::to_string(onset)).c_str());
      const control::CommandEnvelopeConfig env = p.controller.envelope;
      const std::vector<double> c = column(r.csv, "command1_m"), x = column(r.csv, "measured1_m");
      for (std::size_t i = 0; i < c.size(); ++i) {
        CHECK_TRUE(std::abs(c[i]) <= env.stroke_m);
        CHECK_TRUE(std::abs(c[i]) <= 1.5 * no_delay_peak);
        CHECK_TRUE(std::abs(x[i]) <= env.stroke_m);
        if (i >= 1) CHECK_TRUE(std::abs(c[i] - c[i - 1]) <= env.velocity_mps * kDt * (1 + 1e-9));
        if (i >= 2) CHECK_TRUE(std::abs(c[i] - 2 * c[i - 1] + c[i - 2]) <= env.acceleration_mps2 * kDt * kDt * (1 + 1e-6));
      }
    }
  }
}

// No trip on a stable run inside its limit's interval less the margin (1 ms), with every protection
// on: each compensation mode with the limit of its own loop, the swept sine and El Centro, at 2 ms
// and at the pure-delay threshold less 0.1 ms. A loop the analysis refuses (no limit) must be
// unstable in emulation; a run that does trip must be unstable without the protections (it
// diverges, or chatters beyond 1.5 x the no-delay peak); and most runs are stable, so that the
// test cannot pass on trips alone.
TEST(RigProtection, NoStableRunBelowTheLimitTripsInAnyCompensationMode) {
  const double plain_threshold = analysis::build_limit(paper_model(), kDt, 0.001, 1).artifact.trip_threshold_s();
  struct Mode {
    control::CompensationMode mode;
    int order;
  };
  const Mode modes[] = {{control::CompensationMode::none, 0},       {control::CompensationMode::polynomial, 1},
                        {control::CompensationMode::polynomial, 2}, {control::CompensationMode::polynomial, 3},
                        {control::CompensationMode::adaptive, 2}};
  int stable = 0, runs = 0, refused = 0;
  for (const sim::GroundMotion& ground : {sim::sine_sweep(0.15, 1.0, 10.0, 0.45, kDt), el_centro(10.0)}) {
    for (const Mode& m : modes) {
      for (const double tau : {0.002, plain_threshold - 0.0001}) {
        sim::EmulationRequest req = rig_request(ground, tau, m.mode, m.order);
        const std::optional<limit::LimitArtifact> lim = limit_for(tau, m.mode, m.order);
        if (!lim) {
          ++refused;
          unprotected(req.controller);
          const sim::EmulationResult free_run = sim::emulate(req);
          CHECK_TEXT(!free_run.summary["stable"].get<bool>(),
                     ("the analysis refused a loop that is stable in emulation at tau = " + std::to_string(tau * 1e3) + " ms").c_str());
          continue;
        }
        if (limit::interval_holding(*lim, tau) < 0) continue;  // outside its interval less the margin: not this test's
        req.limit = *lim;        const sim::EmulationResult r = sim::emulate(req);
        CHECK_TRUE(r.error.empty());
        ++runs;
        if (!r.summary["tripped"].get<bool>()) {
          ++stable;
          continue;
        }
        // It tripped: without the protections the same run must be unstable.
        unprotected(req.controller);
        const sim::EmulationResult free_run = sim::emulate(req);
        double peak = 0.0;
        for (const double c : column(free_run.csv, "command1_m")) peak = std::max(peak, std::abs(c));
        const double no_delay_peak = free_run.summary["no_delay_peak_abs_disp_m"][0].get<double>();
        CHECK_TEXT(!free_run.summary["stable"].get<bool>() || peak > 1.5 * no_delay_peak,
                   ("a stable run tripped " + r.summary["trip_reason"].get<std::string>() + " at tau = " +
                    std::to_string(tau * 1e3) + " ms")
                       .c_str());
      }
    }
  }
  // Measured: 18 runs armed, none tripped; poly:3 at 5.12 ms refused (both records), unstable.
  CHECK_TRUE(stable >= runs - 2);
  CHECK_TRUE(runs >= 16);
  CHECK_TRUE(refused <= 2);
}

namespace {

// The loop of issue 17's interlock acceptance: poly:1 compensating tau_c = 8 ms on the paper model,
// whose rig-loop limit (1 ms margin) holds the actuator delays (1.70, 13.58) ms. El Centro 0.5 g.
sim::RigOptions poly1_rig(const limit::LimitArtifact* lim, double delay_s, double duration_s, const sim::GroundMotion& g) {
  sim::RigOptions o;
  o.dt_s = kDt;
  o.actuator.delay_s = delay_s;
  o.duration_s = duration_s;
  o.controller.compensation = control::CompensationMode::polynomial;
  o.controller.polynomial_order = 1;
  o.controller.compensated_delay_s = 0.008;
  o.controller.envelope.stroke_m = 1.0;
  o.controller.force_limit_N = 1e7;
  o.controller.interlock = lim != nullptr;
  o.limit = lim;
  o.ground = [&g](double t) { return sim::accel_at(g, t); };
  return o;
}

double peak_abs(const std::vector<Eigen::VectorXd>& series) {
  double peak = 0.0;
  for (const Eigen::VectorXd& v : series) peak = std::max(peak, v.cwiseAbs().maxCoeff());
  return peak;
}

}  // namespace

// A delay that ramps out of the stable interval, up through its upper edge or down through its
// lower one, trips delay_limit on the actuator delay estimate while the response is still within
// 1.5 x the no-delay peak; the residual delay (target -> measured) stays far below its threshold,
// so only the interval check can see it. Without the interlock the same ramp runs away. Measured:
// up to 20 ms, trip at 4.18 s (the trip edge 12.58 ms crossed at 4.05 s), peak 0.96 x the no-delay
// peak; down to 0, trip at 6.42 s (2.70 ms crossed at 6.30 s), peak 1.05 x.
TEST(RigProtection, ADelayRampOutOfTheStableIntervalTripsBeforeTheResponseGrows) {
  const std::optional<limit::LimitArtifact> lim = limit_for(0.008, control::CompensationMode::polynomial, 1);
  CHECK_TRUE(lim.has_value());
  LONGS_EQUAL(1, lim->interval_count);
  const double lo = lim->stable_intervals[0].lo_s, hi = lim->stable_intervals[0].hi_s;
  DOUBLES_EQUAL(1.7028e-3, lo, 1e-6);
  DOUBLES_EQUAL(13.5767e-3, hi, 1e-6);
  const sim::GroundMotion ground = el_centro(12.0);
  const std::vector<model::Story> stories = paper_model().stories;
  sim::RigOptions reference = poly1_rig(nullptr, 0.0, 12.0, ground);
  reference.controller.compensation = control::CompensationMode::none;
  const double no_delay_peak = peak_abs(sim::run_rig_mode(stories, reference).numerical_m);
  struct Ramp {
    double end_delay_s;
    double edge_s;
  };
  for (const Ramp ramp : {Ramp{0.020, hi}, Ramp{0.0, lo}}) {
    const auto ramped = [&](const limit::LimitArtifact* l) {
      sim::RigOptions o = poly1_rig(l, 0.008, 12.0, ground);
      if (l == nullptr) unprotected(o.controller);
      o.actuator.ramp_start_s = 1.0;
      o.actuator.ramp_end_s = 9.0;
      o.actuator.ramp_end_delay_s = ramp.end_delay_s;
      return sim::run_rig_mode(stories, o);
    };
    const double crossing_s = 1.0 + 8.0 * (ramp.edge_s - 0.008) / (ramp.end_delay_s - 0.008);
    const sim::RigRun free_run = ramped(nullptr);
    CHECK_TRUE(free_run.error.empty());
    CHECK_TEXT(peak_abs(free_run.numerical_m) > 1.5 * no_delay_peak, "the ramp must destabilise the unprotected loop");

    const sim::RigRun r = ramped(&*lim);
    CHECK_TRUE(r.error.empty());
    STRCMP_EQUAL("delay_limit", control::to_string(r.trip_reason));
    const double peak = peak_abs(r.numerical_m);
    char what[200];
    std::snprintf(what, sizeof what, "ramp to %.0f ms: tripped at %.3f s (the edge %.2f ms crossed at %.3f s), peak %.4f m, no-delay peak %.4f m",
                  ramp.end_delay_s * 1e3, r.trip_time_s, ramp.edge_s * 1e3, crossing_s, peak, no_delay_peak);
    CHECK_TEXT(peak <= 1.5 * no_delay_peak, what);
    CHECK_TEXT(r.trip_time_s < crossing_s + 0.5, what);
    const std::size_t k = static_cast<std::size_t>(std::lround(r.trip_time_s / kDt));
    CHECK_TEXT(r.residual_delay_s[k] < lim->trip_threshold_s() - 0.004, what);
    const double estimate = r.actuator_delay_s[k](0);
    CHECK_TEXT(ramp.end_delay_s > 0.008 ? estimate >= hi - lim->margin_s : estimate <= lo + lim->margin_s, what);
  }
}

// No run inside the interval less the margin trips: poly:1 at tau_c = 8 ms with its limit, at
// actual delays near both trip edges and at the nominal one, El Centro and the swept sine.
TEST(RigProtection, NoRunInsideTheStableIntervalLessTheMarginTrips) {
  const std::optional<limit::LimitArtifact> lim = limit_for(0.008, control::CompensationMode::polynomial, 1);
  CHECK_TRUE(lim.has_value());
  const double lo = lim->stable_intervals[0].lo_s + lim->margin_s, hi = lim->stable_intervals[0].hi_s - lim->margin_s;
  const std::vector<model::Story> stories = paper_model().stories;
  for (const sim::GroundMotion& ground : {sim::sine_sweep(0.15, 1.0, 10.0, 0.45, kDt), el_centro(10.0)}) {
    for (const double tau : {lo + 0.0005, 0.008, hi - 0.0005}) {
      const sim::RigRun r = sim::run_rig_mode(stories, poly1_rig(&*lim, tau, 10.0, ground));
      CHECK_TRUE(r.error.empty());
      CHECK_TEXT(r.trip_reason == control::TripReason::none,
                 ("tripped " + std::string(control::to_string(r.trip_reason)) + " at tau_a = " + std::to_string(tau * 1e3) +
                  " ms, t = " + std::to_string(r.trip_time_s) + " s")
                     .c_str());
    }
  }
}
