#include "limit_command.hpp"

#include <cmath>
#include <cstring>
#include <stdexcept>

#include "methods.hpp"
#include "rths/model/model_hash.hpp"
#include "rths/version.hpp"

namespace rths::analysis {

namespace {

limit::LimitArtifact artifact_header(const FrameModel& model) {
  limit::LimitArtifact a{};
  a.format_version = limit::kFormatVersion;
  a.tool_version = {};
  std::strncpy(a.tool_version.data(), kVersion, a.tool_version.size() - 1);
  a.story_count = static_cast<std::uint32_t>(model.stories.size());
  a.lambda = model.integration.lambda;
  a.substeps = 1;  // single rate; command_order and target_latency_ticks stay 0
  a.model_sha256 = model::model_hash(model.stories.data(), model.stories.size());
  return a;
}

}  // namespace

LimitBuild build_limit(const FrameModel& model, double dt_s, double margin_s, int pade_order) {
  LimitBuild b;
  std::vector<DelayModel> methods = select_methods("discrete-pade", pade_order, dt_s);
  methods.push_back(select_methods("discrete-exact", pade_order, dt_s).front());
  b.results = run_methods(model, methods);

  const CriticalDelayResult* best = nullptr;
  for (const CriticalDelayResult& r : b.results) {
    if (r.unstable_without_delay)
      throw LimitBuildError("the loop is unstable without any delay at dt = " + std::to_string(dt_s) +
                            " s (" + r.method.method_name() + "): no limit can make it safe");
    if (r.found && (best == nullptr || r.tau_cr_s < best->tau_cr_s)) best = &r;
  }
  if (best == nullptr)
    throw LimitBuildError("no critical delay up to 1 s: the loop stays stable, nothing to enforce");
  if (!(margin_s >= 0.0) || !(margin_s < best->tau_cr_s))
    throw std::invalid_argument("--margin-s must be in [0, tau_cr) = [0, " + std::to_string(best->tau_cr_s) +
                                ") s (got " + std::to_string(margin_s) + ")");

  limit::LimitArtifact& a = b.artifact;
  a = artifact_header(model);
  const bool pade = best->method.kind == DelayKind::pade;
  a.method = pade ? limit::Method::discrete_pade : limit::Method::discrete_exact;
  a.pade_order = pade ? static_cast<std::uint8_t>(best->method.pade_order) : 0;
  a.critical_mode = static_cast<std::uint16_t>(best->critical_mode);
  a.tau_cr_s = best->tau_cr_s;
  a.omega_cr_rad_s = best->omega_cr_rad_s;
  a.margin_s = margin_s;
  a.dt_s = dt_s;
  limit::seal(a);

  b.provenance["model_source"] = model.source;
  b.provenance["model_name"] = model.name;
  b.provenance["chosen"] = "the smaller critical delay of discrete-pade and discrete-exact at dt_s";
  b.provenance["results"] = nlohmann::json::array();
  for (const CriticalDelayResult& r : b.results) b.provenance["results"].push_back(result_to_json(r));
  return b;
}

LimitBuild build_multi_rate_limit(const FrameModel& model, const MultiRateLoop& loop, double margin_s) {
  const MultiRateCriticalDelay r = multi_rate_critical_delay(model.stories, loop);  // validates the loop
  const double step = loop.tick_s * loop.substeps;
  if (r.unstable_without_delay)
    throw LimitBuildError("the multi-rate loop is unstable without any delay (tick " + std::to_string(loop.tick_s) +
                          " s, " + std::to_string(loop.substeps) + " substeps): no limit can make it safe");
  if (!r.found) throw LimitBuildError("no critical delay up to 0.1 s: the multi-rate loop stays stable, nothing to enforce");
  if (!(margin_s >= 0.0) || !(margin_s < r.tau_cr_s))
    throw std::invalid_argument("--margin-s must be in [0, tau_cr) = [0, " + std::to_string(r.tau_cr_s) + ") s (got " +
                                std::to_string(margin_s) + ")");
  LimitBuild b;
  limit::LimitArtifact& a = b.artifact;
  a = artifact_header(model);
  a.lambda = loop.lambda;
  a.method = limit::Method::multi_rate_lifted;
  a.pade_order = 0;
  const Eigen::VectorXd w = natural_frequencies(assemble_frame(model.stories));
  int mode = 0;
  double best = 0.25;
  for (Eigen::Index i = 0; i < w.size(); ++i) {
    const double rel = std::abs(w(i) - r.omega_cr_rad_s) / w(i);
    if (rel < best) best = rel, mode = static_cast<int>(i) + 1;
  }
  a.critical_mode = static_cast<std::uint16_t>(mode);
  a.tau_cr_s = r.tau_cr_s;
  a.omega_cr_rad_s = r.omega_cr_rad_s;
  a.margin_s = margin_s;
  a.dt_s = loop.tick_s;
  const limit::LoopRates rates = limit::loop_rates(loop.substeps, loop.command_order, loop.target_latency_ticks);
  a.substeps = rates.substeps;
  a.command_order = rates.command_order;
  a.target_latency_ticks = rates.target_latency_ticks;
  limit::seal(a);

  b.provenance["model_source"] = model.source;
  b.provenance["model_name"] = model.name;
  b.provenance["chosen"] = "multi-rate-lifted: tau_cr of the one-integration-step map of the multi-rate loop";
  b.provenance["integration_step_s"] = step;
  b.provenance["lifted_states"] = r.lifted_states;
  b.provenance["critical_mode_rule"] = "the frame mode whose natural frequency is nearest omega_cr (within 25 %)";
  return b;
}

}  // namespace rths::analysis
