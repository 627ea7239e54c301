// rths-analyze region (delay_region.hpp): the stable region of two actuators' delays. Its
// intercepts against the single-actuator tau_cr of a frame whose other tested column is
// computed instead (another assembly of the same loop), its diagonal against critical-delay's
// equal-delay tau_cr, every boundary point a root of det(I + H G) on the boundary, the largest
// box against the traced boundary, and the refusals by name.

#include <cmath>
#include <complex>
#include <filesystem>
#include <numbers>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "analysis_test_support.hpp"
#include "command_runner.hpp"
#include "critical_delay.hpp"
#include "delay_region.hpp"
#include "frame_matrices.hpp"
#include "methods.hpp"
#include "model_file.hpp"
#include "paths.hpp"
#include "test_files.hpp"

#include <CppUTest/TestHarness.h>

using namespace rths::analysis;

namespace {

constexpr double kDt = 1.0 / 2048.0;

FrameModel model_of(std::vector<rths::model::Story> stories) {
  FrameModel m;
  m.name = "region test";
  m.stories = std::move(stories);
  m.integration.lambda = 4.0;
  m.integration.dt_s = kDt;
  return m;
}

double rel(double a, double b) { return std::abs(a - b) / std::abs(b); }

std::vector<DelayModel> exact_methods() {
  return {select_methods(std::string("continuous-exact"), 1, kDt).front(), select_methods(std::string("discrete-exact"), 1, kDt).front()};
}

}  // namespace

TEST_GROUP(DelayRegion){};

// Stories 1 and 3 tested columns (0-based 0 and 2), every floor computed; and the example file.
TEST(DelayRegion, InterceptsAreTheSingleActuatorTauCrWithTheOtherColumnComputed) {
  const std::vector<std::vector<rths::model::Story>> frames = {
      rths::test::shear_frame({0, 2}, 3, {0, 2}),
      load_model_file(rths::test::source_path("examples/two_columns.toml"), {}).stories};
  for (const auto& stories : frames) {
    const FrameModel m = model_of(stories);
    for (const DelayModel& method : exact_methods()) {
      const DelayRegion r = delay_region(m, method, 4.0, {Eigen::Vector2d(1.0, 1.0)});
      CHECK_EQUAL(0, r.open_rays);
      CHECK_TRUE(r.boundary.size() == 721);
      for (int j = 0; j < 2; ++j) {
        // The other tested column computed: a frame with one actuator, assembled as such.
        std::vector<rths::model::Story> one = stories;
        const std::size_t other = j == 0 ? 2 : 0;
        one[other].force_from = one[other].mass_from = rths::model::Substructure::numerical;
        const CriticalDelayResult alone = critical_delay(assemble_frame(one), method, 4.0);
        CHECK_TRUE(alone.found);
        const RegionPoint& p = j == 0 ? r.boundary.front() : r.boundary.back();
        const double intercept = j == 0 ? p.tau1_s : p.tau2_s;
        CHECK_TEXT(rel(intercept, alone.tau_cr_s) < 1e-9,
                   (method.method_name() + " actuator " + std::to_string(j + 1) + ": intercept " + std::to_string(intercept) +
                    " vs " + std::to_string(alone.tau_cr_s))
                       .c_str());
        CHECK_TRUE(rel(p.omega_rad_s, alone.omega_cr_rad_s) < 1e-7);
        CHECK_TRUE(rel(r.alone[static_cast<std::size_t>(j)].tau_cr_s, alone.tau_cr_s) < 1e-9);
      }
      // The diagonal: both delays equal is critical-delay's tau_cr.
      const RegionPoint& mid = r.boundary[360];
      const CriticalDelayResult equal = critical_delay(assemble_frame(stories), method, 4.0);
      CHECK_TRUE(rel(mid.tau1_s, equal.tau_cr_s) < 1e-9);
      CHECK_TRUE(rel(mid.tau2_s, equal.tau_cr_s) < 1e-9);
    }
  }
}

TEST(DelayRegion, EveryBoundaryPointIsARootOnTheBoundary) {
  const FrameModel m = model_of(rths::test::shear_frame({0, 2}, 3, {0, 2}));
  const FrameMatrices f = assemble_frame(m.stories);
  for (const DelayModel& method : exact_methods()) {
    const DelayRegion r = delay_region(m, method, 4.0, {});
    const LoopModel L = method.domain == Domain::continuous ? continuous_loop(f) : discrete_loop(f, kDt, 4.0);
    double worst = 0.0;
    for (const RegionPoint& p : r.boundary) {
      const Eigen::MatrixXcd G = local_interface_transfer(L, local_boundary_point(L, p.omega_rad_s));
      Eigen::Matrix2cd T = Eigen::Matrix2cd::Identity();
      const std::complex<double> h1 = std::polar(1.0, -p.omega_rad_s * p.tau1_s), h2 = std::polar(1.0, -p.omega_rad_s * p.tau2_s);
      T.row(0) += h1 * G.row(0);
      T.row(1) += h2 * G.row(1);
      const double scale = 1.0 + G.norm() * G.norm();
      worst = std::max(worst, std::abs(T.determinant()) / scale);
    }
    CHECK_TEXT(worst < 1e-9, ("largest |det(I + H G)| " + std::to_string(worst)).c_str());
    // Star-shaped from the origin, as traced: each point's radius is the first crossing, so it
    // never exceeds the search limit and the angles ascend.
    for (std::size_t i = 1; i < r.boundary.size(); ++i) CHECK_TRUE(r.boundary[i].alpha_rad > r.boundary[i - 1].alpha_rad);
  }
}

TEST(DelayRegion, TheLargestBoxTouchesTheBoundaryAndStaysInside) {
  const FrameModel m = model_of(load_model_file(rths::test::source_path("examples/two_columns.toml"), {}).stories);
  const DelayModel method = exact_methods()[1];
  const std::vector<Eigen::Vector2d> dirs = {Eigen::Vector2d(1.0, 1.0), Eigen::Vector2d(1.0, 3.0), Eigen::Vector2d(2.0, 1.0)};
  const DelayRegion r = delay_region(m, method, 4.0, dirs, {0.0, 1441, 20000});
  CHECK_EQUAL(3, static_cast<int>(r.boxes.size()));
  for (const RegionBox& b : r.boxes) {
    // Inside: no traced boundary point lies in the box (below both corners, up to rounding) ...
    // ... and touching: one lies in the box grown by 1 %.
    bool inside = true, touches = false;
    for (const RegionPoint& p : r.boundary) {
      if (p.tau1_s < b.corner_s(0) * (1.0 - 1e-9) && p.tau2_s < b.corner_s(1) * (1.0 - 1e-9)) inside = false;
      if (p.tau1_s <= b.corner_s(0) * 1.01 && p.tau2_s <= b.corner_s(1) * 1.01) touches = true;
    }
    CHECK_TEXT(inside, ("a boundary point inside the box along (" + std::to_string(b.direction(0)) + ", " + std::to_string(b.direction(1)) + ")").c_str());
    CHECK_TRUE(touches);
    CHECK_TRUE(std::abs(b.corner_s(1) / b.corner_s(0) - b.direction(1) / b.direction(0)) < 1e-12);
  }
  // The square's corner is on the diagonal: at most the equal-delay tau_cr.
  CHECK_TRUE(r.boxes[0].corner_s(0) <= r.equal.tau_cr_s * (1.0 + 1e-9));
}

TEST(DelayRegion, RefusesWhatItCannotTrace) {
  const FrameModel one = model_of(rths::test::shear_frame({1}, 2));
  try {
    delay_region(one, exact_methods()[0], 4.0, {});
    FAIL("a frame with one actuator was accepted");
  } catch (const std::invalid_argument& e) {
    STRCMP_CONTAINS("two actuators", e.what());
  }
  const FrameModel two = model_of(rths::test::shear_frame({0, 2}, 3, {0, 2}));
  try {
    delay_region(two, select_methods(std::string("discrete-pade"), 1, kDt).front(), 4.0, {});
    FAIL("a Pade method was accepted");
  } catch (const std::invalid_argument& e) {
    STRCMP_CONTAINS("exact delay", e.what());
  }
  try {
    delay_region(two, exact_methods()[0], 4.0, {Eigen::Vector2d(0.0, 1.0)});
    FAIL("a direction with a zero was accepted");
  } catch (const std::invalid_argument& e) {
    STRCMP_CONTAINS("--direction", e.what());
  }
}

TEST(DelayRegion, CommandLineWritesTheBoundaryAndRefusesByName) {
  rths::test::TempDir dir("rths_region");
  const std::string model = rths::test::source_path("examples/two_columns.toml");
  const std::string three = rths::test::source_path("examples/three_columns.toml");
  const auto boxes = rths::test::run_program({rths::test::kAnalyzeExe, "region", three, "--direction", "1,3,2", "--json"});
  CHECK_EQUAL(0, boxes.code);
  const nlohmann::json jb = nlohmann::json::parse(boxes.out);
  CHECK_EQUAL(3u, jb["boxes"][0]["tau_s"].size());
  CHECK_TRUE(std::abs(jb["boxes"][0]["tau_s"][1].get<double>() / jb["boxes"][0]["tau_s"][0].get<double>() - 3.0) < 1e-12);
  const auto ok = rths::test::run_program({rths::test::kAnalyzeExe, "region", model, "--json", "--out", dir.file("out")});
  CHECK_EQUAL(0, ok.code);
  const nlohmann::json j = nlohmann::json::parse(ok.out);
  STRCMP_EQUAL("discrete-exact", j["method"].get<std::string>().c_str());
  CHECK_TRUE(j["intercepts"]["tau1_s"].get<double>() > 0.0 && j["intercepts"]["tau2_s"].get<double>() > 0.0);
  const std::vector<std::string> lines = rths::test::read_lines(dir.file("out/region_boundary.csv"));
  STRCMP_EQUAL("tau1_s,tau2_s", lines.at(0).c_str());
  CHECK_EQUAL(722, static_cast<int>(lines.size()));
  CHECK_TRUE(std::filesystem::exists(dir.file("out/region.png")) || !std::filesystem::exists("/usr/bin/gnuplot"));
  struct Bad {
    std::vector<std::string> args;
    const char* names;
  };
  const std::vector<Bad> bad = {
      {{"region", rths::test::source_path("examples/paper_2dof.toml")}, "two actuators"},
      {{"region", model, "--method", "discrete-pade"}, "--method"},
      {{"region", model, "--direction", "1"}, "--direction"},
      {{"region", model, "--direction", "1,-2"}, "--direction"},
      {{"region", model, "--rays", "2"}, "--rays"},
      {{"region", model, "--tau-max-s", "-1"}, "--tau-max-s"},
      {{"region", three, "--direction", "1,1"}, "--direction must be 3 positive numbers"},
      {{"region", three, "--direction", "1,1,-1"}, "--direction must be 3 positive numbers"},
      {{"region", three, "--rays", "100"}, "--rays and --tau-max-s"},
  };
  for (const Bad& b : bad) {
    std::vector<std::string> args = {rths::test::kAnalyzeExe};
    args.insert(args.end(), b.args.begin(), b.args.end());
    const auto r = rths::test::run_program(args);
    CHECK_EQUAL_TEXT(2, r.code, rths::test::describe(r).c_str());
    STRCMP_CONTAINS(b.names, r.err.c_str());
    STRCMP_EQUAL("", r.out.c_str());
  }
}

// Three tested columns: the sampled box against the exact two-actuator one, and the single-actuator
// tau_cr against frames with the other columns computed.
TEST(DelayRegion, ThreeActuatorsBoxes) {
  const std::vector<rths::model::Story> stories = rths::test::shear_frame({0, 2, 4}, 5, {0, 2, 4});
  const FrameModel m = model_of(stories);
  const DelayModel method = exact_methods()[1];
  Eigen::VectorXd cube = Eigen::VectorXd::Ones(3), flat(3);
  flat << 1.0, 1.0, 1e-6;  // actuator 3's delay kept at ~0: the box is two actuators' with it undelayed
  const ActuatorBoxes b = actuator_boxes(m, method, 4.0, {cube, flat});
  CHECK_EQUAL(2, static_cast<int>(b.boxes.size()));
  for (int j = 0; j < 3; ++j) {
    std::vector<rths::model::Story> one = stories;
    for (int k : {0, 2, 4})
      if (k != 2 * j) one[static_cast<std::size_t>(k)].force_from = one[static_cast<std::size_t>(k)].mass_from = rths::model::Substructure::numerical;
    const CriticalDelayResult alone = critical_delay(assemble_frame(one), method, 4.0);
    CHECK_TEXT(rel(b.alone[static_cast<std::size_t>(j)].tau_cr_s, alone.tau_cr_s) < 1e-9, ("actuator " + std::to_string(j + 1)).c_str());
  }
  CHECK_TRUE(b.boxes[0].corner_s(0) <= b.equal.tau_cr_s * (1.0 + 1e-6));  // the diagonal holds a crossing point: no further
  std::vector<rths::model::Story> two = stories;
  two[4].force_from = two[4].mass_from = rths::model::Substructure::numerical;
  const DelayRegion r2 = delay_region(model_of(two), method, 4.0, {Eigen::Vector2d(1.0, 1.0)});
  const double exact = r2.boxes.at(0).corner_s(0), sampled = b.boxes[1].corner_s(0);
  CHECK_TEXT(rel(sampled, exact) < 1e-6, ("sampled " + std::to_string(sampled) + " vs exact " + std::to_string(exact)).c_str());
  try {
    Eigen::VectorXd wrong(2);
    wrong << 1.0, 1.0;
    actuator_boxes(m, method, 4.0, {wrong});
    FAIL("a direction of two numbers for three actuators was accepted");
  } catch (const std::invalid_argument& e) {
    STRCMP_CONTAINS("--direction must be 3 positive numbers", e.what());
  }
}
