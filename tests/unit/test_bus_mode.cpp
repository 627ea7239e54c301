// Bus mode (host_sim/src/bus_emulator.hpp: ControllerNode and the actuator node exchanging the
// protocol's frames over an in-process bus) against rig mode (the same controller and specimen
// without frames), in the library and through `rths-sim emulate --mode bus`.
//
// The node samples at the controller's next tick (sample_lead_s = 0) and the bus latency is
// below a tick, so bus mode is rig mode tick for tick through the frames: the two differ only by
// the protocol's rounding, which the bound below is derived from.

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <complex>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "paths.hpp"
#include "actuator_loop.hpp"
#include "analysis_test_support.hpp"
#include "bus_emulator.hpp"
#include "command_runner.hpp"
#include "critical_delay.hpp"
#include "frame_matrices.hpp"
#include "loop_model.hpp"
#include "rig_emulator.hpp"
#include "test_files.hpp"

#include <CppUTest/TestHarness.h>

using namespace rths;
using test::kLoopDt;

namespace {

constexpr double kDelay = 0.002;

// How far bus mode's numerical floors may be from rig mode's, for a linear frame at a delay.
// The frames round to nearest (16-bit fields; nothing is clipped on these records):
//   e_c, each command, to the displacement LSB dx: |e_c| <= dx / 2;
//   e_f, each measured force, to the force LSB dF:  |e_f| <= dF / 2
//   (the measured displacement too, but only the monitors and estimators read it, and none of
//   them acts on these runs).
// The signals move tens of LSBs per tick, so each rounding error is uniform and independent from
// tick to tick: white, of variance LSB^2 / 12. Both enter the linear loop: e_f as a force on the
// numerical floors, where the measured force enters them (FrameMatrices::U), which the controller
// integrates; e_c as a drift error of the interface story, whose forces k e_c + c de_c/dt act on
// both its floors (the physical one through the specimen, the numerical one through the measured
// force; FrameMatrices::Kr, Cr). A white force sequence of variance s^2, one value per tick, gives
// a mode of unit modal mass at w, zeta a displacement variance s^2 dt / (4 zeta w^3) (its impulse
// response's energy; a run from rest approaches it from below). With the frame's mass-normalised
// mode shapes phi_i, the loop's w_i and zeta_i at the delay (the analysis tool's discrete loop,
// continued from the undelayed poles), and the modes added by the triangle inequality, the RMS
// of numerical floor j's difference is at most sigma_j, where
//   sigma_j^2 = dt sum_r [ (sum_i |phi_ij| |phi_i . (Kr_r + j w_i Cr_r)| g_i)^2 dx^2 / 12
//                        + (sum_i |phi_ij| |phi_i . U_r| g_i)^2 dF^2 / 12 ],   g_i = 1 / sqrt(4 zeta_i w_i^3).
// For the paper model at 2 ms with the bench scaling sigma_1 = 0.23 um, 8.6e-6 of rig mode's peak
// of 26.8 mm. The bounds: RMS 1.5 sigma, the half for what the modal picture leaves out (the
// delayed loop's mode shapes are not quite the frame's, the Gui-lambda step's response not quite
// the continuous one); peak 5 x that, since a Gaussian process passes 5 RMS among the ~2 f_2 T =
// 160 extremes of a 10 s run (f_2 = 8.1 Hz) with probability ~160 exp(-25/2) = 6e-4. Measured on
// the paper model (10 s of El Centro): RMS 0.150 um, peak 0.435 um.
constexpr double kModelAllowance = 1.5, kPeakFactor = 5.0;

Eigen::VectorXd rig_vs_bus_sigma(const std::vector<model::Story>& stories, double lambda, double delay_s,
                                 const protocol::Scaling& lsb) {
  const analysis::FrameMatrices f = analysis::assemble_frame(stories);
  const analysis::LoopModel loop = analysis::discrete_loop(f, kLoopDt, lambda);
  const analysis::DelayModel exact{analysis::Domain::discrete, analysis::DelayKind::exact, 1, kLoopDt};
  const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> shapes(f.K, f.M);  // V^T M V = I, ascending
  const Eigen::MatrixXd& phi = shapes.eigenvectors();
  const std::vector<std::complex<double>> undelayed = analysis::inherent_mode_poles(loop);
  LONGS_EQUAL(f.dofs(), undelayed.size());
  std::vector<double> w, g;
  for (int i = 0; i < f.dofs(); ++i) {
    const std::complex<double> p0 = undelayed[static_cast<std::size_t>(i)];
    // Mode i of the loop is mode i of the frame (both by frequency; Gui-lambda keeps them within 1 %).
    const double frame_w = std::sqrt(shapes.eigenvalues()(i));
    DOUBLES_EQUAL(frame_w, analysis::pole_frequency(loop, p0), 0.01 * frame_w);
    const std::optional<std::complex<double>> p = analysis::continue_root(loop, exact, p0, 0.0, delay_s);
    CHECK_TRUE(p.has_value());
    const double zeta = analysis::equivalent_damping(loop, *p);
    CHECK_TRUE(zeta > 0.0);
    w.push_back(analysis::pole_frequency(loop, *p));
    g.push_back(1.0 / std::sqrt(4.0 * zeta * w.back() * w.back() * w.back()));
  }
  std::vector<int> numerical;
  for (std::size_t j = 0; j < stories.size(); ++j)
    if (stories[j].mass_from == model::Substructure::numerical) numerical.push_back(static_cast<int>(j));
  Eigen::VectorXd sigma(static_cast<Eigen::Index>(numerical.size()));
  for (std::size_t n = 0; n < numerical.size(); ++n) {
    double var = 0.0;
    for (int r = 0; r < f.interfaces(); ++r) {
      double command = 0.0, force = 0.0;
      for (int i = 0; i < f.dofs(); ++i) {
        const double here = std::abs(phi(numerical[n], i)) * g[static_cast<std::size_t>(i)];
        const double k = phi.col(i).dot(f.Kr.row(r).transpose()), c = phi.col(i).dot(f.Cr.row(r).transpose());
        command += here * std::hypot(k, w[static_cast<std::size_t>(i)] * c);
        force += here * std::abs(phi.col(i).dot(f.U.col(r)));
      }
      const double dx = command * lsb.displacement_lsb_m, dF = force * lsb.force_lsb_n;
      var += (dx * dx + dF * dF) / 12.0;
    }
    sigma(static_cast<Eigen::Index>(n)) = std::sqrt(kLoopDt * var);
  }
  return sigma;
}

// sigma_1 of the paper model at 2 ms with the bench scaling.
double paper_sigma() {
  const analysis::FrameModel m = analysis::load_model_file(rths::test::source_path("examples/paper_2dof.toml"));
  return rig_vs_bus_sigma(m.stories, m.integration.lambda, kDelay, test::bench_scale().scaling)(0);
}

sim::RigOptions paper_rig(const sim::GroundMotion& g, double duration) {
  sim::RigOptions o;
  o.dt_s = kLoopDt;
  o.actuator.delay_s = kDelay;
  o.duration_s = duration;
  o.controller.interlock = false;
  o.ground = [&g](double t) { return sim::accel_at(g, t); };
  return o;
}

sim::BusOptions bus_of(const sim::RigOptions& rig) {
  sim::BusOptions b;
  b.rig = rig;
  b.protocol = test::bench_scale();
  return b;  // sample_lead_s = 0: the node samples at the rig's instants
}

// Largest |a - b| of the first actuator's entries over the ticks up to t_end.
double largest_difference(const std::vector<Eigen::VectorXd>& a, const std::vector<Eigen::VectorXd>& b,
                          const std::vector<double>& t, double t_end) {
  double d = 0.0;
  for (std::size_t k = 0; k < t.size() && t[k] <= t_end; ++k) d = std::max(d, std::abs(a[k](0) - b[k](0)));
  return d;
}

}  // namespace

TEST_GROUP(BusMode){};

TEST(BusMode, ReproducesRigModeWithinTheProtocolsQuantisation) {
  const double duration = 10.0;
  const std::vector<model::Story> stories = test::paper_stories();
  const sim::GroundMotion g = test::el_centro_half_g();
  const sim::RigOptions o = paper_rig(g, duration);
  const sim::RigRun rig = sim::run_rig_mode(stories, o);
  const sim::RigRun bus = sim::run_bus_mode(stories, bus_of(o));
  CHECK_EQUAL(std::string(), rig.error);
  CHECK_EQUAL(std::string(), bus.error);
  // The same record: one entry per tick, the same sizes.
  LONGS_EQUAL(rig.time_s.size(), bus.time_s.size());
  LONGS_EQUAL(1, bus.numerical_floors);
  LONGS_EQUAL(1, bus.physical_floors);
  LONGS_EQUAL(1, bus.actuators);

  double se = 0.0, peak = 0.0;
  std::size_t n = 0;
  for (; n < rig.time_s.size() && rig.time_s[n] <= duration; ++n) {
    const double d = bus.numerical_m[n](0) - rig.numerical_m[n](0);
    se += d * d;
    peak = std::max(peak, std::abs(rig.numerical_m[n](0)));
  }
  const double rms = std::sqrt(se / static_cast<double>(n));
  const double largest = largest_difference(bus.numerical_m, rig.numerical_m, rig.time_s, duration);
  const double rms_bound = kModelAllowance * paper_sigma();
  const double peak_bound = kPeakFactor * rms_bound;
  CHECK_TEXT(rms <= rms_bound, ("RMS difference " + std::to_string(rms / peak) + " of the peak, bound " +
                                  std::to_string(rms_bound / peak)).c_str());
  CHECK_TEXT(largest <= peak_bound, ("peak difference " + std::to_string(largest / peak) + " of the peak, bound " +
                                     std::to_string(peak_bound / peak)).c_str());
  // The commands differ as x1 does; the measured displacement also by the two roundings: the
  // node's actuator follows breakpoints within dx/2 of the bus's commands, and its sample is
  // rounded by dx/2 again.
  const double dx = test::bench_scale().scaling.displacement_lsb_m;
  const double commands = largest_difference(bus.command_m, rig.command_m, rig.time_s, duration);
  CHECK_TRUE(commands <= peak_bound);
  CHECK_TRUE(largest_difference(bus.measured_m, rig.measured_m, rig.time_s, duration) <= dx + commands);
  // The same decisions: neither tripped.
  CHECK_TRUE(rig.final_state == control::State::completed);
  CHECK_TRUE(bus.final_state == rig.final_state);
  CHECK_TRUE(bus.trip_reason == rig.trip_reason);
}

// A stroke limit of 20 mm, below the run's peak: rig mode trips stroke_limit when a target
// breaks it. The targets of the two modes differ by less than the peak bound (as x1 does), and
// rig mode's breaking target and the one before it are farther from the limit than that: bus
// mode trips at the same tick, for the same reason.
TEST(BusMode, TripsWhereRigModeTrips) {
  const std::vector<model::Story> stories = test::paper_stories();
  const sim::GroundMotion g = test::el_centro_half_g();
  sim::RigOptions o = paper_rig(g, 3.0);
  const double stroke = 0.020;
  o.controller.envelope.stroke_m = stroke;
  const sim::RigRun rig = sim::run_rig_mode(stories, o);
  const sim::RigRun bus = sim::run_bus_mode(stories, bus_of(o));
  CHECK_TRUE(rig.final_state == control::State::tripped);
  STRCMP_EQUAL("stroke_limit", control::to_string(rig.trip_reason));
  // The trip is stamped with the tick count after the breaking tick: its record is the one before.
  const auto k = static_cast<std::size_t>(std::lround(rig.trip_time_s / kLoopDt)) - 1;
  const double margin = std::min(std::abs(rig.target_m[k](0)) - stroke, stroke - std::abs(rig.target_m[k - 1](0)));
  const double peak_bound = kPeakFactor * kModelAllowance * paper_sigma();
  CHECK_TRUE(margin > peak_bound);
  CHECK_TRUE(largest_difference(bus.target_m, rig.target_m, rig.time_s, rig.trip_time_s - kLoopDt) <= peak_bound);
  CHECK_TRUE(bus.final_state == control::State::tripped);
  CHECK_TRUE(bus.trip_reason == rig.trip_reason);
  DOUBLES_EQUAL(rig.trip_time_s, bus.trip_time_s, 0.0);
}

// Every size rig mode has (1-5 numerical floors with one actuator, 2-3 with two) runs over the
// bus, with the default scaling (0.5 N, 5 um: these frames carry kN and cm; El Centro at 0.2 g
// keeps their forces within the 16-bit field's 16 kN), and stays within the quantisation bound
// above of rig mode, all numerical floors together (RMS of the difference's norm against the
// norm of the sigma_j). Measured: 0.15-0.65 of the bound. Two actuators ride the classic
// 2-actuator layout: both forces in every frame, each displacement in every second one (which
// only the monitors read). Other sizes, scalars and settings are refused, naming what.
TEST(BusMode, RunsEveryRigModeSizeAndRefusesTheRest) {
  struct Case {
    std::vector<model::Story> stories;
    int numerical, actuators;
  };
  const sim::GroundMotion g = sim::scale_to_pga(test::el_centro_half_g(), 0.2);
  const std::vector<Case> cases = {{test::shear_frame({1}, 2), 1, 1},        {test::shear_frame({2}, 3), 2, 1},
                                   {test::shear_frame({3}, 4), 3, 1},        {test::shear_frame({4}, 5), 4, 1},
                                   {test::shear_frame({5}, 6), 5, 1},        {test::shear_frame({0, 2}, 3, {0}), 2, 2},
                                   {test::shear_frame({0, 3}, 4, {0}), 3, 2}};
  for (const Case& c : cases) {
    sim::RigOptions o;
    o.dt_s = kLoopDt;
    o.actuator.delay_s = 0.001;
    o.duration_s = 1.5;
    o.controller.interlock = false;
    o.ground = [&g](double t) { return sim::accel_at(g, t); };
    sim::BusOptions b;
    b.rig = o;
    const sim::RigRun rig = sim::run_rig_mode(c.stories, o);
    const sim::RigRun bus = sim::run_bus_mode(c.stories, b);
    CHECK_EQUAL(std::string(), bus.error);
    LONGS_EQUAL(c.numerical, bus.numerical_floors);
    LONGS_EQUAL(c.actuators, bus.actuators);
    LONGS_EQUAL(rig.physical_floors, bus.physical_floors);
    LONGS_EQUAL(rig.time_s.size(), bus.time_s.size());
    CHECK_TRUE(rig.final_state == control::State::completed);
    CHECK_TRUE(bus.final_state == control::State::completed);
    double se = 0.0;
    for (std::size_t k = 0; k < rig.time_s.size(); ++k) se += (bus.numerical_m[k] - rig.numerical_m[k]).squaredNorm();
    const double rms = std::sqrt(se / static_cast<double>(rig.time_s.size()));
    const double bound = kModelAllowance * rig_vs_bus_sigma(c.stories, o.lambda, o.actuator.delay_s, b.protocol.scaling).norm();
    CHECK_TEXT(rms <= bound, ("RMS difference " + std::to_string(rms) + " m, bound " + std::to_string(bound)).c_str());
  }
  sim::RigOptions o;
  o.ground = [&g](double t) { return sim::accel_at(g, t); };
  o.duration_s = 0.1;
  o.controller.interlock = false;
  sim::BusOptions b;
  b.rig = o;
  STRCMP_CONTAINS("bus mode is built for 1-5 numerical floors with one actuator, or 2-3 with two (this model: 6",
                  sim::run_bus_mode(test::shear_frame({6}, 7), b).error.c_str());
  b.rig.scalar = sim::ControllerScalar::float32;
  STRCMP_CONTAINS("double only", sim::run_bus_mode(test::paper_stories(), b).error.c_str());
  b.rig.scalar = sim::ControllerScalar::float64;
  b.node.sample_lead_s = 1.0;
  STRCMP_CONTAINS("actuator node: sample_lead_s", sim::run_bus_mode(test::paper_stories(), b).error.c_str());
  b.node.sample_lead_s = 0.0;
  b.protocol.scaling.force_lsb_n = 0.0;
  STRCMP_CONTAINS("protocol configuration is invalid", sim::run_bus_mode(test::paper_stories(), b).error.c_str());
  b.protocol = protocol::Config{};
  sim::BusLoopFaults f;
  f.latency_s = -1.0;
  STRCMP_CONTAINS("latency_s", sim::run_bus_mode(test::paper_stories(), b, f).error.c_str());
  b.rig.controller.interlock = true;  // and no limit
  STRCMP_CONTAINS("refused to arm", sim::run_bus_mode(test::paper_stories(), b).error.c_str());
}

namespace {

using CliResult = rths::test::CommandResult;

CliResult sim_cli(const std::string& args) { return rths::test::run_command(rths::test::kSimExe, args); }

const std::string kPaperModel = rths::test::source_path("examples/paper_2dof.toml");

}  // namespace

TEST_GROUP(BusModeCli) {
  rths::test::TempDir tmp{"rths_bus_cli"};
  const std::string& dir = tmp.path();
  std::string record, common;
  void setup() override {
    CHECK_TEXT(tmp.ok(), "mkdtemp failed");
    // El Centro's first 3 s (its peak ground acceleration at 2.1 s is in them): a short run.
    std::ifstream in(rths::test::data_path("ground_motions/elcentro_1940_ns_chopra.csv"));
    record = dir + "/elcentro_3s.csv";
    std::ofstream out(record);
    std::string line;
    for (int i = 0; std::getline(in, line) && i <= 151; ++i) out << line << "\n";
    common = "emulate '" + kPaperModel + "' --excitation '" + record +
             "' --scale-g 0.5 --dt 0.00048828125 --delay-s 0.002 --interlock off ";
  }
};

// `rths-sim emulate --mode bus` with the bench scaling against `--mode rig`: the same summary
// within the quantisation bound (BusMode above; the largest difference of x1 bounds the
// difference of its peaks), the same decisions, the same history columns and length.
TEST(BusModeCli, ModeBusReproducesModeRig) {
  const CliResult rig = sim_cli(common + "--mode rig --out '" + dir + "/rig'");
  LONGS_EQUAL_TEXT(0, rig.code, rths::test::describe(rig).c_str());
  const CliResult bus = sim_cli(common + "--mode bus --force-lsb-n 0.002 --displacement-lsb-m 2e-6 --out '" + dir + "/bus' --json");
  LONGS_EQUAL_TEXT(0, bus.code, rths::test::describe(bus).c_str());
  const nlohmann::json r = nlohmann::json::parse(rths::test::read_file(dir + "/rig/summary.json"));
  const nlohmann::json b = nlohmann::json::parse(rths::test::read_file(dir + "/bus/summary.json"));
  CHECK_TRUE(nlohmann::json::parse(bus.out) == b);  // --json prints the summary
  STRCMP_EQUAL("bus", b["mode"].get<std::string>().c_str());
  DOUBLES_EQUAL(0.002, b["force_lsb_n"].get<double>(), 0.0);
  DOUBLES_EQUAL(2e-6, b["displacement_lsb_m"].get<double>(), 0.0);
  DOUBLES_EQUAL(0.0, b["sample_lead_s"].get<double>(), 0.0);
  STRCMP_EQUAL("double", b["controller_scalar"].get<std::string>().c_str());
  const double peak_bound = kPeakFactor * kModelAllowance * paper_sigma();
  DOUBLES_EQUAL(r["peak_abs_disp_m"][0].get<double>(), b["peak_abs_disp_m"][0].get<double>(), peak_bound);
  CHECK_TRUE(r["tripped"] == b["tripped"]);
  CHECK_FALSE(b["tripped"].get<bool>());
  CHECK_TRUE(r["final_state"] == b["final_state"]);
  CHECK_TRUE(b["stable"].get<bool>());
  const std::vector<std::string> rh = rths::test::read_lines(dir + "/rig/history.csv");
  const std::vector<std::string> bh = rths::test::read_lines(dir + "/bus/history.csv");
  LONGS_EQUAL(rh.size(), bh.size());
  STRCMP_EQUAL(rh.at(0).c_str(), bh.at(0).c_str());
  // Without the options, the scaling is rths-controller's and rths-actuator's (protocol::Scaling).
  const CliResult plain = sim_cli(common + "--mode bus --out '" + dir + "/plain' --json");
  LONGS_EQUAL_TEXT(0, plain.code, rths::test::describe(plain).c_str());
  const nlohmann::json p = nlohmann::json::parse(plain.out);
  DOUBLES_EQUAL(protocol::Scaling{}.force_lsb_n, p["force_lsb_n"].get<double>(), 0.0);
  DOUBLES_EQUAL(protocol::Scaling{}.displacement_lsb_m, p["displacement_lsb_m"].get<double>(), 0.0);
}

TEST(BusModeCli, BadBusOptionsAreNamedAndExit2) {
  struct Case {
    const char* args;
    const char* message;
  };
  for (const Case& c : {Case{"--mode bus --scalar float", "bus mode runs the controller in double only"},
                        Case{"--mode rig --force-lsb-n 0.002", "--force-lsb-n needs --mode bus"},
                        Case{"--displacement-lsb-m 2e-6", "--displacement-lsb-m needs --mode bus"},
                        Case{"--mode rig --sample-lead-s 1e-4", "--sample-lead-s needs --mode bus"},
                        Case{"--mode bus --force-lsb-n 0", "--force-lsb-n must be in [1e-06, 1000] N (got 0)"},
                        Case{"--mode bus --displacement-lsb-m -2e-6", "--displacement-lsb-m must be in [1e-09, 0.001] m (got -2e-06)"},
                        Case{"--mode bus --sample-lead-s 0.001", "--sample-lead-s must be >= 0 and below the tick"},
                        Case{"--mode bus --interlock on", "--limit"},
                        Case{"--mode can", "--mode must be paper, rig or bus"}}) {
    std::string args = common + c.args + " --out '" + dir + "/run'";
    const std::size_t off = args.find("--interlock off ");
    if (std::string(c.args).find("--interlock") != std::string::npos) args.erase(off, std::string("--interlock off ").size());
    const CliResult r = sim_cli(args);
    LONGS_EQUAL_TEXT(2, r.code, rths::test::describe(r).c_str());
    STRCMP_CONTAINS(c.message, r.err.c_str());
    CHECK_FALSE(std::filesystem::exists(dir + "/run"));
  }
}
