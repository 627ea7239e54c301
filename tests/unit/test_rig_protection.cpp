// The protections that guard the rig rather than the tau_cr promise (docs/safety.md), in rig mode
// on the paper model at dt = 1/2048 s: an over-compensated loop that chatters at the Nyquist rate
// trips `instability` within milliseconds with no command outside the envelope ever sent, and no
// stable run trips in any compensation mode.
// Everything is read back from the history rths-sim writes (EmulationResult::csv).

#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "emulation.hpp"
#include "excitation.hpp"
#include "limit_command.hpp"
#include "paths.hpp"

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

}  // namespace

TEST_GROUP(RigProtection){};

// The runs: poly:3 at 8 ms and poly:2 at 16 ms (El Centro 0.5 g, limit with a 1 ms margin),
// with the interlock on and off. Unprotected, each chatters at the Nyquist rate until the stroke
// limit; protected, each trips `instability` within 10 ms of the chatter's onset, and every
// command sent stays within the stroke, the velocity and the acceleration limit and within 1.5 x
// the no-delay peak of the floor it drives; the measured displacement stays inside the stroke.
TEST(RigProtection, OverCompensationChatterTripsInstabilityAndNothingOutsideTheEnvelopeIsSent) {
  const sim::GroundMotion ground = el_centro(1.0);
  const limit::LimitArtifact lim = analysis::build_limit(paper_model(), kDt, 0.001, 1).artifact;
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

    for (const bool interlock : {true, false}) {
      sim::EmulationRequest p = rig_request(ground, k.delay_s, control::CompensationMode::polynomial, k.order);
      p.controller.interlock = interlock;
      if (interlock) p.limit = lim;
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

// No trip on a stable run below tau_cr - margin (1 ms), with every protection on: each
// compensation mode, the swept sine and El Centro, at 2 ms and at the threshold less 0.1 ms. A run
// that does trip must be unstable without the protections (it diverges, or chatters beyond 1.5 x
// the no-delay peak); and most runs are stable, so that the test cannot pass on trips alone.
TEST(RigProtection, NoStableRunBelowTheLimitTripsInAnyCompensationMode) {
  const limit::LimitArtifact lim = analysis::build_limit(paper_model(), kDt, 0.001, 1).artifact;
  struct Mode {
    control::CompensationMode mode;
    int order;
  };
  const Mode modes[] = {{control::CompensationMode::none, 0},       {control::CompensationMode::polynomial, 1},
                        {control::CompensationMode::polynomial, 2}, {control::CompensationMode::polynomial, 3},
                        {control::CompensationMode::adaptive, 2}};
  int stable = 0, runs = 0;
  for (const sim::GroundMotion& ground : {sim::sine_sweep(0.15, 1.0, 10.0, 0.45, kDt), el_centro(10.0)}) {
    for (const Mode& m : modes) {
      for (const double tau : {0.002, lim.trip_threshold_s() - 0.0001}) {
        sim::EmulationRequest req = rig_request(ground, tau, m.mode, m.order);
        req.limit = lim;
        const sim::EmulationResult r = sim::emulate(req);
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
  CHECK_TRUE(stable >= runs - 4);
}
