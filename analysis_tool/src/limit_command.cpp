#include "limit_command.hpp"

#include <cmath>
#include <cstring>
#include <stdexcept>

#include "methods.hpp"
#include "rths/model/model_hash.hpp"
#include "rths/version.hpp"

namespace rths::analysis {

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
  a.format_version = limit::kFormatVersion;
  a.tool_version = {};
  std::strncpy(a.tool_version.data(), kVersion, a.tool_version.size() - 1);
  const bool pade = best->method.kind == DelayKind::pade;
  a.method = pade ? limit::Method::discrete_pade : limit::Method::discrete_exact;
  a.pade_order = pade ? static_cast<std::uint8_t>(best->method.pade_order) : 0;
  a.critical_mode = static_cast<std::uint16_t>(best->critical_mode);
  a.story_count = static_cast<std::uint32_t>(model.stories.size());
  a.tau_cr_s = best->tau_cr_s;
  a.omega_cr_rad_s = best->omega_cr_rad_s;
  a.margin_s = margin_s;
  a.dt_s = dt_s;
  a.lambda = model.integration.lambda;
  a.model_sha256 = model::model_hash(model.stories.data(), model.stories.size());
  limit::seal(a);

  b.provenance["model_source"] = model.source;
  b.provenance["model_name"] = model.name;
  b.provenance["chosen"] = "the smaller critical delay of discrete-pade and discrete-exact at dt_s";
  b.provenance["results"] = nlohmann::json::array();
  for (const CriticalDelayResult& r : b.results) b.provenance["results"].push_back(result_to_json(r));
  return b;
}

}  // namespace rths::analysis
