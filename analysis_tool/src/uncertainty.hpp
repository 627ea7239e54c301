#pragma once
// What if the specimen is not as modelled: tau_cr as a distribution (rths-analyze uncertainty).
// Story parameters are varied by factors on their nominal values, drawn from the distributions a
// SPEC names; every sample is analysed by the methods of critical-delay.
//
// SPEC (docs/cli.md): storyN.PARAMETER=DISTRIBUTION, stories from 1 at the ground, PARAMETER
// mass | stiffness | damping (the model's mass_kg, stiffness_N_per_m, damping_Ns_per_m), and
//   normal:MEAN:SD         the factor ~ N(MEAN, SD^2)            (SD >= 0; a factor <= 0 is refused)
//   uniform:LO:HI          the factor ~ U(LO, HI)                (0 < LO <= HI)
//   lognormal:MEDIAN:S     the factor = MEDIAN exp(S Z), Z ~ N(0, 1) (MEDIAN > 0, S >= 0)
// e.g. story2.stiffness=normal:1.0:0.10.
//
// Reproducible: the draws come from std::mt19937_64 (fully specified by the standard) turned into
// uniforms and normals by this file's own formulas (not std::*_distribution, whose algorithms
// differ between libraries), so a seed gives the same samples everywhere.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "critical_delay.hpp"
#include "model_file.hpp"
#include "output_dir.hpp"

namespace rths::analysis {

struct Variation {
  enum class Parameter : std::uint8_t { mass, stiffness, damping };
  enum class Distribution : std::uint8_t { normal, uniform, lognormal };
  std::size_t story = 0;  // 1-based
  Parameter parameter = Parameter::stiffness;
  Distribution distribution = Distribution::normal;
  double a = 1.0, b = 0.0;  // normal: mean, sd; uniform: lo, hi; lognormal: median, s
  std::string text;         // the SPEC as given
  bool bounded() const { return distribution == Distribution::uniform; }
};

// Parses one SPEC for a frame of `stories` stories. Throws std::invalid_argument naming the SPEC
// and what is wrong with it.
Variation parse_variation(const std::string& spec, std::size_t stories);

struct UncertaintyOptions {
  std::size_t samples = 1000;
  std::uint64_t seed = 1;
  double delay_s = 0.0;  // P(tau_cr < delay_s) is reported when > 0
};

// One method's tau_cr over the samples. A sample unstable without delay counts 0; one stable up
// to the search's limit counts that limit (never below the planned delay).
struct MethodUncertainty {
  DelayModel method;
  std::vector<double> tau_s;  // per sample, in draw order
  double mean = 0.0, std = 0.0, p01 = 0.0, p05 = 0.0, p50 = 0.0, min = 0.0;
  std::size_t below = 0;      // samples with tau_cr < delay_s
  double p_below = 0.0, ci95_lo = 0.0, ci95_hi = 0.0;  // below / samples, Wilson's 95 % interval
  // The smallest tau_cr over a grid of the bounded variations' support (5 levels each up to 4
  // of them, the corners beyond), the others at their median; NaN without a bounded variation.
  double worst_case_tau_s = 0.0;
  std::vector<double> worst_case_factors;  // per variation
  // At the nominal model, per variation: d tau_cr / d log p (tau_cr_sensitivity, from the
  // crossing condition); empty without a crossing.
  double nominal_tau_s = 0.0;
  std::vector<std::optional<double>> dtau_dlog_p;
};

struct UncertaintyResult {
  std::vector<Variation> variations;
  UncertaintyOptions options;
  std::vector<std::vector<double>> factors;  // [sample][variation]
  std::vector<MethodUncertainty> methods;
};

// Draws the factors and analyses every sample (critical modes not traced: only tau_cr is needed),
// and the nominal model's sensitivities.
// Throws std::invalid_argument for a drawn factor <= 0 (naming the SPEC and the sample) or a sample
// outside the verified range. Cost: samples x one critical_delays() of the frame.
UncertaintyResult run_uncertainty(const FrameModel& model, const std::vector<Variation>& variations,
                                  const std::vector<DelayModel>& methods, const UncertaintyOptions& opt);

// The tau_cr a limit at `percentile` (0 < P < 100) holds: the P-th percentile, over the samples,
// of each sample's smallest tau_cr over the methods run (the limit's own rule: the smaller of
// discrete-pade and discrete-exact). Precondition: r has samples and methods.
double percentile_tau(const UncertaintyResult& r, double percentile);

// The model's stories with the factors applied.
std::vector<model::Story> varied_stories(const std::vector<model::Story>& stories, const std::vector<Variation>& v,
                                         const std::vector<double>& factors);

// The p-quantile of sorted values by linear interpolation between order statistics (numpy's
// default, "linear"). Precondition: !sorted.empty(), 0 <= p <= 1.
double quantile(const std::vector<double>& sorted, double p);

// Wilson's score interval at 95 % for k successes in n trials.
void wilson_interval(std::size_t k, std::size_t n, double& lo, double& hi);

// {"samples", "seed", "variations", "methods": [{"method", "tau_cr_s": {"mean", "std", "p01",
// "p05", "p50", "min"}, "probability_below": {"delay_s", "p", "ci95"}, "worst_case": {...},
// "sensitivities": [{"parameter", "dtau_cr_dlog_p_s"}]}]},
// and with one method its block's keys at the top level too.
nlohmann::json uncertainty_document(const FrameModel& model, const UncertaintyResult& r);
std::string uncertainty_table(const FrameModel& model, const UncertaintyResult& r);

// uncertainty.json, uncertainty_samples.csv (the factors and tau_cr per method of every sample),
// uncertainty_histogram.csv, uncertainty_cdf.csv, and the scripts of uncertainty_histogram and
// uncertainty_cdf (PNG and SVG, rendered by the caller).
OutputFiles uncertainty_outputs(const FrameModel& model, const UncertaintyResult& r);
std::vector<std::string> uncertainty_plot_scripts();

}  // namespace rths::analysis
