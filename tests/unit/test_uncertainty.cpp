// rths-analyze uncertainty (uncertainty.hpp): the SPEC syntax and its refusals, reproducible
// draws, the statistics, and P(tau_cr < T) against a direct integration of the stiffness effect.

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <fstream>

#include <nlohmann/json.hpp>

#include "command_runner.hpp"
#include "critical_delay.hpp"
#include "frame_matrices.hpp"
#include "limit_file.hpp"
#include "methods.hpp"
#include "model_file.hpp"
#include "paths.hpp"
#include "test_files.hpp"
#include "uncertainty.hpp"

#include <CppUTest/TestHarness.h>

using namespace rths::analysis;

namespace {

FrameModel paper() { return load_model_file(rths::test::source_path("examples/paper_2dof.toml")); }

std::string refusal(const std::string& spec) {
  try {
    parse_variation(spec, 2);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

double continuous_exact_tau(const FrameModel& m, double stiffness_factor) {
  const Variation v = parse_variation("story2.stiffness=normal:1:0.1", 2);
  CriticalDelayOptions opt;
  opt.trace_mode = false;
  return critical_delays(assemble_frame(varied_stories(m.stories, {v}, {stiffness_factor})),
                         select_methods(std::string("continuous-exact"), 1, m.integration.dt_s), 4.0, opt)
      .front()
      .tau_cr_s;
}

}  // namespace

TEST_GROUP(Uncertainty){};

TEST(Uncertainty, SpecsAreParsedAndBadOnesRefusedByName) {
  const Variation v = parse_variation("story2.stiffness=normal:1.0:0.10", 2);
  LONGS_EQUAL(2, v.story);
  CHECK(v.parameter == Variation::Parameter::stiffness && v.distribution == Variation::Distribution::normal);
  DOUBLES_EQUAL(0.10, v.b, 0.0);
  CHECK(parse_variation("story1.damping=uniform:0.5:1.5", 2).bounded());
  CHECK(parse_variation("story1.mass=lognormal:1:0.2", 2).distribution == Variation::Distribution::lognormal);
  STRCMP_CONTAINS("the standard deviation must be >= 0", refusal("story2.stiffness=normal:1:-0.1").c_str());
  STRCMP_CONTAINS("story 3 is not in the model", refusal("story3.mass=normal:1:0.1").c_str());
  STRCMP_CONTAINS("unknown parameter 'height'", refusal("story1.height=normal:1:0.1").c_str());
  STRCMP_CONTAINS("unknown distribution 'beta'", refusal("story1.mass=beta:1:0.1").c_str());
  STRCMP_CONTAINS("'x' is not a finite number", refusal("story1.mass=normal:x:0.1").c_str());
  STRCMP_CONTAINS("0 < LO <= HI", refusal("story1.mass=uniform:1.5:0.5").c_str());
  STRCMP_CONTAINS("expected storyN.PARAMETER=DISTRIBUTION", refusal("stiffness=normal:1:0.1").c_str());
  STRCMP_CONTAINS("normal:MEAN:SD", refusal("story1.mass=normal:1").c_str());
  // Every refusal names the SPEC it is about.
  STRCMP_CONTAINS("--vary story1.mass=normal:1", refusal("story1.mass=normal:1").c_str());
}

TEST(Uncertainty, TheSameSeedGivesTheSameSamplesAndAnotherSeedOthers) {
  const FrameModel m = paper();
  const std::vector<Variation> v = {parse_variation("story2.stiffness=normal:1:0.1", 2), parse_variation("story2.damping=uniform:0.5:1.5", 2)};
  const auto methods = select_methods(std::string("discrete-exact"), 1, m.integration.dt_s);
  UncertaintyOptions o;
  o.samples = 200;
  o.seed = 7;
  const UncertaintyResult a = run_uncertainty(m, v, methods, o), b = run_uncertainty(m, v, methods, o);
  CHECK(a.factors == b.factors);
  CHECK(a.methods[0].tau_s == b.methods[0].tau_s);
  o.seed = 8;
  CHECK(run_uncertainty(m, v, methods, o).factors != a.factors);
  // The statistics are those of the samples: the quantiles by numpy's linear rule, the uniform
  // factors inside their support, the worst case on it no larger than any sample's.
  std::vector<double> s = a.methods[0].tau_s;
  std::sort(s.begin(), s.end());
  DOUBLES_EQUAL(s.front(), a.methods[0].min, 0.0);
  DOUBLES_EQUAL(0.5 * (s[99] + s[100]), a.methods[0].p50, 1e-15);
  DOUBLES_EQUAL(s[1] + 0.99 * (s[2] - s[1]), a.methods[0].p01, 1e-15);
  for (const auto& f : a.factors) CHECK(f[1] >= 0.5 && f[1] < 1.5);
  // The worst case: damping on its grid 0.5, 0.75 .. 1.5, the stiffness at its median 1.
  double worst = 1.0, at = 0.0;
  for (const double d : {0.5, 0.75, 1.0, 1.25, 1.5}) {
    CriticalDelayOptions opt;
    opt.trace_mode = false;
    const double t = critical_delays(assemble_frame(varied_stories(m.stories, v, {1.0, d})), methods, 4.0, opt).front().tau_cr_s;
    if (t < worst) worst = t, at = d;
  }
  DOUBLES_EQUAL(worst, a.methods[0].worst_case_tau_s, 0.0);
  CHECK(a.methods[0].worst_case_factors == (std::vector<double>{1.0, at}));
}

TEST(Uncertainty, WilsonIntervalIsTheKnownOne) {
  double lo = 0.0, hi = 0.0;
  wilson_interval(50, 100, lo, hi);  // 0.5 +- : 0.40383 .. 0.59617
  DOUBLES_EQUAL(0.40383153, lo, 1e-7);
  DOUBLES_EQUAL(0.59616847, hi, 1e-7);
  wilson_interval(0, 10, lo, hi);
  DOUBLES_EQUAL(0.0, lo, 0.0);
  DOUBLES_EQUAL(0.27753279, hi, 1e-7);
}

// P(tau_cr < 6 ms) with the specimen's stiffness factor ~ N(1, 0.1^2), damping fixed: the Monte
// Carlo estimate's 95 % interval holds the probability integrated directly. tau_cr falls as the
// specimen stiffens (checked on a grid), so the region is f > f*, tau_cr(f*) = 6 ms, found by
// bisection, and P = 1 - Phi((f* - 1) / 0.1).
TEST(Uncertainty, ProbabilityBelowAgreesWithADirectIntegration) {
  const FrameModel m = paper();
  const double T = 0.006;
  double prev = continuous_exact_tau(m, 0.6);
  for (double f = 0.62; f <= 1.4; f += 0.02) {
    const double t = continuous_exact_tau(m, f);
    CHECK(t < prev);
    prev = t;
  }
  double lo = 0.6, hi = 1.4;
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    (continuous_exact_tau(m, mid) < T ? hi : lo) = mid;
  }
  const double fstar = 0.5 * (lo + hi);
  const double p_direct = 0.5 * std::erfc((fstar - 1.0) / 0.1 / std::sqrt(2.0));
  UncertaintyOptions o;
  o.samples = 4000;  // a 95 % interval about 0.03 wide
  o.seed = 2026;
  o.delay_s = T;
  const UncertaintyResult r =
      run_uncertainty(m, {parse_variation("story2.stiffness=normal:1:0.1", 2)}, select_methods(std::string("continuous-exact"), 1, m.integration.dt_s), o);
  const MethodUncertainty& u = r.methods[0];
  CHECK_TEXT(u.ci95_lo <= p_direct && p_direct <= u.ci95_hi,
             ("P direct " + std::to_string(p_direct) + ", Monte Carlo " + std::to_string(u.p_below) + " [" + std::to_string(u.ci95_lo) +
              ", " + std::to_string(u.ci95_hi) + "]")
                 .c_str());
  CHECK(p_direct > 0.1 && p_direct < 0.9);  // a probability the test can tell from 0 or 1
}

TEST(Uncertainty, AFactorThatIsNotPositiveIsRefused) {
  const FrameModel m = paper();
  UncertaintyOptions o;
  o.samples = 2000;
  try {
    run_uncertainty(m, {parse_variation("story2.stiffness=normal:1:0.5", 2)}, select_methods(std::string("discrete-exact"), 1, m.integration.dt_s), o);
    FAIL("a negative stiffness factor was accepted");
  } catch (const std::invalid_argument& e) {
    STRCMP_CONTAINS("<= 0, which no story has", e.what());
  }
  o.samples = 0;
  CHECK_THROWS(std::invalid_argument, run_uncertainty(m, {}, select_methods(std::string("discrete-exact"), 1, m.integration.dt_s), o));
}

// The sensitivities from the crossing condition against central differences of tau_cr solved
// again at p (1 +- 1e-5): every method, the specimen's stiffness and damping and the numerical
// floor's mass, to 1e-4 relative.
TEST(Uncertainty, SensitivitiesAgreeWithFiniteDifferences) {
  const FrameModel m = paper();
  const std::vector<Variation> v = {parse_variation("story2.stiffness=normal:1:0.1", 2), parse_variation("story2.damping=uniform:0.5:1.5", 2),
                                    parse_variation("story1.mass=lognormal:1:0.05", 2), parse_variation("story1.stiffness=normal:1:0.1", 2)};
  const auto methods = select_methods(std::nullopt, 1, m.integration.dt_s);
  UncertaintyOptions o;
  o.samples = 1;
  const UncertaintyResult r = run_uncertainty(m, v, methods, o);
  CriticalDelayOptions opt;
  opt.trace_mode = false;
  const double h = 1e-5;
  for (std::size_t i = 0; i < v.size(); ++i) {
    std::vector<double> up(v.size(), 1.0), down(v.size(), 1.0);
    up[i] = 1.0 + h, down[i] = 1.0 - h;
    const auto a = critical_delays(assemble_frame(varied_stories(m.stories, v, up)), methods, 4.0, opt);
    const auto b = critical_delays(assemble_frame(varied_stories(m.stories, v, down)), methods, 4.0, opt);
    for (std::size_t k = 0; k < methods.size(); ++k) {
      const double fd = (a[k].tau_cr_s - b[k].tau_cr_s) / (2.0 * h);
      CHECK(r.methods[k].dtau_dlog_p[i].has_value());
      const double an = *r.methods[k].dtau_dlog_p[i];
      CHECK_TEXT(std::abs(an - fd) <= 1e-4 * std::abs(fd),
                 (v[i].text + " " + methods[k].method_name() + ": analytic " + std::to_string(an) + ", finite difference " + std::to_string(fd)).c_str());
    }
  }
}

// limit --percentile: the artifact's tau_cr is the percentile of the same draws (same seed) of
// each sample's smaller discrete-pade / discrete-exact tau_cr, the provenance records the
// distribution and the seed, and the file reads back sealed.
TEST(Uncertainty, LimitAtAPercentile) {
  rths::test::TempDir dir{"rths_limit_percentile"};
  const std::string model = rths::test::source_path("examples/paper_2dof.toml");
  const std::string out = dir.file("limit.json");
  const rths::test::CommandResult r = rths::test::run_command(
      rths::test::kAnalyzeExe, "limit '" + model + "' --dt 0.00048828125 --margin-s 0.0005 --percentile 5 --vary story2.stiffness=normal:1:0.1 "
                               "--vary story2.damping=uniform:0.5:1.5 --samples 500 --seed 11 --out '" + out + "'");
  LONGS_EQUAL_TEXT(0, r.code, rths::test::describe(r).c_str());
  STRCMP_CONTAINS("the 5 % percentile of 500 samples (seed 11)", r.out.c_str());
  FrameModel m = paper();
  m.integration.dt_s = 0.00048828125;
  UncertaintyOptions o;
  o.samples = 500;
  o.seed = 11;
  std::vector<DelayModel> two = select_methods(std::string("discrete-pade"), 1, m.integration.dt_s);
  two.push_back(select_methods(std::string("discrete-exact"), 1, m.integration.dt_s).front());
  const UncertaintyResult u = run_uncertainty(
      m, {parse_variation("story2.stiffness=normal:1:0.1", 2), parse_variation("story2.damping=uniform:0.5:1.5", 2)}, two, o);
  const rths::limit::LimitArtifact a = read_limit_file(out);
  DOUBLES_EQUAL(percentile_tau(u, 5.0), a.tau_cr_s, 0.0);
  CHECK(a.tau_cr_s < u.methods[1].nominal_tau_s);
  std::ifstream f(out);
  const nlohmann::json j = nlohmann::json::parse(f);
  CHECK(j["provenance"]["percentile"]["seed"] == 11);
  CHECK(j["provenance"]["percentile"]["variations"][1] == "story2.damping=uniform:0.5:1.5");
}
