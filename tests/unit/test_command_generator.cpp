// The multi-rate predictor-corrector (rths/control/command_generator.hpp): exact on polynomials
// of its order, the single-rate loop at N = 1, no steps at integration boundaries (bounded
// increments and second differences, which a hold between targets violates), late targets, and
// no heap.

#include <cmath>
#include <vector>

#include "allocation_counter.hpp"
#include "rths/control/command_generator.hpp"

#include <CppUTest/TestHarness.h>

using rths::control::CommandGenerator;
using Gen = CommandGenerator<1, double>;
using Vec = Gen::VecR;

namespace {

Vec v(double x) { return Vec::Constant(x); }

// Runs `blocks` integration steps of the trajectory d(s) (s in integration steps), the target of
// each block set after tick `j0` of it (the integration finishing part-way through the block, as
// it does on a controller that spreads the integration over the block). Returns every command.
template <typename F>
std::vector<double> generate(Gen& g, F d, int blocks, int j0) {
  std::vector<double> out;
  g.reset(v(d(0.0)));
  for (int b = 0; b < blocks; ++b) {
    for (int j = 0; j < g.substeps(); ++j) {
      if (j == j0) CHECK_TRUE(g.set_target(v(d(b + 1.0))));
      out.push_back(g.next()(0));
    }
  }
  return out;
}

struct Smoothness {
  double max_step, max_second;
};

// Over ticks `from`.. (a run starts at rest; a sine from t = 0 starts at full speed with one
// target of history, which is not what is measured here).
Smoothness smoothness(const std::vector<double>& c, std::size_t from = 40) {
  Smoothness s{0.0, 0.0};
  for (std::size_t k = from + 1; k < c.size(); ++k) s.max_step = std::max(s.max_step, std::abs(c[k] - c[k - 1]));
  for (std::size_t k = from + 2; k < c.size(); ++k) s.max_second = std::max(s.max_second, std::abs(c[k] - 2 * c[k - 1] + c[k - 2]));
  return s;
}

}  // namespace

TEST_GROUP(CommandGenerator){};

TEST(CommandGenerator, ConfigureRefusesBadValuesAndChangesNothing) {
  Gen g;
  CHECK_TRUE(g.configure(10, 2));
  CHECK_FALSE(g.configure(0, 2));
  CHECK_FALSE(g.configure(10, 0));
  CHECK_FALSE(g.configure(10, 4));
  LONGS_EQUAL(10, g.substeps());
  LONGS_EQUAL(2, g.order());
}

TEST(CommandGenerator, WithOneSubstepEveryCommandIsItsTarget) {
  for (int order = 1; order <= 3; ++order) {
    Gen g;
    CHECK_TRUE(g.configure(1, order));
    auto d = [](double s) { return 0.01 * std::sin(0.3 * s) + 1e-4 * s * s; };
    const std::vector<double> c = generate(g, d, 200, 0);
    for (int k = 0; k < 200; ++k) DOUBLES_EQUAL(d(k + 1.0), c[static_cast<std::size_t>(k)], 0.0);
    LONGS_EQUAL(0, g.late_blocks());
  }
}

TEST(CommandGenerator, ExactOnPolynomialsOfItsOrderWhereverTheTargetArrives) {
  // Once p + 1 targets are known, order p reproduces a polynomial of degree p at every tick,
  // predicting and correcting alike (the switch point lies on the same polynomial).
  const double a[4] = {1e-3, 2e-4, -3e-5, 4e-6};
  for (int order = 1; order <= 3; ++order) {
    auto d = [&](double s) {
      double x = 0.0;
      for (int i = order; i >= 0; --i) x = x * s + a[i];
      return x;
    };
    for (int j0 : {0, 1, 4, 9}) {
      Gen g;
      CHECK_TRUE(g.configure(10, order));
      const std::vector<double> c = generate(g, d, 12, j0);
      for (std::size_t k = static_cast<std::size_t>(10 * order); k < c.size(); ++k)
        DOUBLES_EQUAL(d(static_cast<double>(k + 1) / 10.0), c[k], 1e-15);
    }
  }
}

TEST(CommandGenerator, EachBlockEndsExactlyOnItsTargetAndThePredictionIsContinuous) {
  Gen g;
  CHECK_TRUE(g.configure(10, 3));
  auto d = [](double s) { return 0.02 * std::sin(2 * M_PI * 5.0 * s * 10.0 / 2048.0); };
  const std::vector<double> c = generate(g, d, 50, 6);
  for (int b = 0; b < 50; ++b) DOUBLES_EQUAL(d(b + 1.0), c[static_cast<std::size_t>(10 * b + 9)], 1e-15);
}

// The paper's split: Delta t = 10/2048 s, delta t = 1/2048 s, a 5 Hz sine of 20 mm (the paper
// model's second mode is near 5 Hz). The exact trajectory's largest increment is A w dt = 0.31 mm
// and its largest second difference A w^2 dt^2 = 4.7 um. Measured with the target after tick 5
// of each block (ratios to the exact values):
//   order 1: increment 1.022, second difference 20.0 (continuous, but a velocity kink per block)
//   order 2: 1.021, 2.22;   order 3: 1.0007, 1.34
// and order 3 with the target after tick 0 / 2 / 8 / 9: increment <= 1.002, second difference
// 1.02 / 1.20 / 1.93 / 2.93. Holding each target until the next makes an increment of a whole
// integration step (10 x) and a second difference of 651 x; a linear ramp between targets (order 1
// with every target known at its block's start) has second-difference spikes of 10 x. The bounds
// below are these with some headroom.
TEST(CommandGenerator, NoStepsAtIntegrationBoundaries) {
  const double A = 0.02, w = 2 * M_PI * 5.0, dt = 1.0 / 2048, N = 10;
  auto d = [&](double s) { return A * std::sin(w * s * N * dt); };
  const double exact_step = A * w * dt, exact_second = A * w * w * dt * dt;
  const double second_bound[4] = {0.0, 25.0, 3.0, 1.6};
  for (int order = 1; order <= 3; ++order) {
    Gen g;
    CHECK_TRUE(g.configure(10, order));
    const Smoothness s = smoothness(generate(g, d, 400, 5));
    CHECK_TEXT(s.max_step < 1.03 * exact_step, ("increment " + std::to_string(s.max_step / exact_step)).c_str());
    CHECK_TEXT(s.max_second < second_bound[order] * exact_second,
               ("order " + std::to_string(order) + ": second difference " + std::to_string(s.max_second / exact_second) + " x exact").c_str());
  }
  for (int j0 : {0, 2, 8, 9}) {
    Gen g;
    CHECK_TRUE(g.configure(10, 3));
    const Smoothness s = smoothness(generate(g, d, 400, j0));
    CHECK_TRUE(s.max_step < 1.01 * exact_step);
    CHECK_TEXT(s.max_second < 3.3 * exact_second, ("target after tick " + std::to_string(j0)).c_str());
  }
  // The bounds can fail: a hold of each target until the next, and a linear ramp between targets.
  std::vector<double> hold, ramp;
  for (int b = 0; b < 400; ++b)
    for (int j = 1; j <= 10; ++j) {
      hold.push_back(d(b + 1.0));
      ramp.push_back(d(b) + (d(b + 1.0) - d(b)) * j / 10.0);
    }
  CHECK_TRUE(smoothness(hold).max_step > 9 * exact_step);
  CHECK_TRUE(smoothness(ramp).max_second > 9 * exact_second);
}

TEST(CommandGenerator, ALateTargetIsCountedAndReplacesItsPrediction) {
  Gen g;
  CHECK_TRUE(g.configure(4, 2));
  g.reset(v(0.0));
  // Blocks 0 and 1 on a line of slope 1 per step; block 2's target does not come in time.
  for (int b = 0; b < 2; ++b)
    for (int j = 0; j < 4; ++j) {
      if (j == 1) g.set_target(v(b + 1.0));
      g.next();
    }
  double last = 0.0;
  for (int j = 0; j < 4; ++j) last = g.next()(0);
  LONGS_EQUAL(1, g.late_blocks());
  DOUBLES_EQUAL(3.0, last, 1e-12);  // the block ended on its prediction
  // The late target (2.5, not the predicted 3) comes during block 3: it replaces the prediction,
  // and block 3 then predicts from it; its own target comes next.
  CHECK_TRUE(g.set_target(v(2.5)));
  CHECK_TRUE(g.set_target(v(3.0)));
  CHECK_FALSE(g.set_target(v(9.0)));  // one target per block
  for (int j = 0; j < 4; ++j) last = g.next()(0);
  DOUBLES_EQUAL(3.0, last, 1e-12);
  LONGS_EQUAL(1, g.late_blocks());
}

TEST(CommandGenerator, GeneratingCommandsDoesNotAllocate) {
  CommandGenerator<3, double> g;
  CHECK_TRUE(g.configure(10, 3));
  g.reset(CommandGenerator<3, double>::VecR::Zero());
  rths::test::start_counting_allocations();
  double sum = 0.0;
  for (int k = 0; k < 1000; ++k) {
    if (k % 10 == 3) g.set_target(CommandGenerator<3, double>::VecR::Constant(std::sin(0.01 * k)));
    sum += g.next()(1);
  }
  LONGS_EQUAL(0, rths::test::stop_counting_allocations());
  CHECK_TRUE(std::isfinite(sum));
}
