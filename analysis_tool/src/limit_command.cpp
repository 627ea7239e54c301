#include "limit_command.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>

#include "delay_region.hpp"
#include "limit_file.hpp"
#include "methods.hpp"
#include "output_dir.hpp"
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

// The pure-delay methods certify [0, tau_cr) of an uncompensated loop behind no dynamics.
void certify_pure_delay(limit::LimitArtifact& a) {
  a.compensation = {};
  a.actuator = {};
  a.nominal_delay_s = 0.0;
  a.interval_count = 1;
  a.stable_intervals = {};
  a.stable_intervals[0] = {0.0, a.tau_cr_s};
}

// The frame's mode whose natural frequency is nearest omega (0 if none is within 25 %).
int nearest_mode(const FrameModel& model, double omega_rad_s) {
  const Eigen::VectorXd w = natural_frequencies(assemble_frame(model.stories));
  int mode = 0;
  double best = 0.25;
  for (Eigen::Index i = 0; i < w.size(); ++i) {
    const double rel = std::abs(w(i) - omega_rad_s) / w(i);
    if (rel < best) best = rel, mode = static_cast<int>(i) + 1;
  }
  return mode;
}

std::string milliseconds(const std::vector<std::pair<double, double>>& intervals) {
  if (intervals.empty()) return "none";
  std::string out;
  for (const auto& [lo, hi] : intervals) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%s[%.4f, %.4f] ms", out.empty() ? "" : ", ", lo * 1e3, hi * 1e3);
    out += buf;
  }
  return out;
}

}  // namespace

LimitBuild build_limit(const FrameModel& model, double dt_s, double margin_s, int pade_order) {
  return build_limit_at(model, dt_s, margin_s, pade_order, std::nullopt, nlohmann::json::object());
}

LimitBuild build_limit_at(const FrameModel& model, double dt_s, double margin_s, int pade_order, std::optional<double> tau_cr_s,
                          const nlohmann::json& extra_provenance) {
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
  const double tau = tau_cr_s.value_or(best->tau_cr_s);
  if (!(margin_s >= 0.0) || !(margin_s < tau))
    throw std::invalid_argument("--margin-s must be in [0, tau_cr) = [0, " + std::to_string(tau) +
                                ") s (got " + std::to_string(margin_s) + ")");

  limit::LimitArtifact& a = b.artifact;
  a = artifact_header(model);
  const bool pade = best->method.kind == DelayKind::pade;
  a.method = pade ? limit::Method::discrete_pade : limit::Method::discrete_exact;
  a.pade_order = pade ? static_cast<std::uint8_t>(best->method.pade_order) : 0;
  a.critical_mode = static_cast<std::uint16_t>(best->critical_mode);
  a.tau_cr_s = tau;
  a.omega_cr_rad_s = best->omega_cr_rad_s;
  a.margin_s = margin_s;
  a.dt_s = dt_s;
  certify_pure_delay(a);
  limit::seal(a);

  b.provenance["model_source"] = model.source;
  b.provenance["model_name"] = model.name;
  b.provenance["chosen"] = "the smaller critical delay of discrete-pade and discrete-exact at dt_s";
  b.provenance.update(extra_provenance);
  b.provenance["results"] = nlohmann::json::array();
  for (const CriticalDelayResult& r : b.results) b.provenance["results"].push_back(result_to_json(r));
  return b;
}

LimitBuild build_region_limit(const FrameModel& model, double dt_s, double margin_s, const Eigen::Vector2d& direction) {
  const DelayModel method = select_methods(std::string("discrete-exact"), 1, dt_s).front();
  const DelayRegion region = delay_region(model, method, model.integration.lambda, {direction});
  if (region.boxes.empty())
    throw LimitBuildError("the two actuators' delays are stable along the direction given: no box edge to enforce");
  const RegionBox& box = region.boxes.front();
  const double smallest = std::min(box.corner_s(0), box.corner_s(1));
  if (!(margin_s >= 0.0) || !(margin_s < smallest))
    throw std::invalid_argument("--margin-s must be in [0, the box's smallest edge) = [0, " + std::to_string(smallest) + ") s (got " +
                                std::to_string(margin_s) + ")");
  LimitBuild b;
  b.results = {region.equal, region.alone[0], region.alone[1]};
  limit::LimitArtifact& a = b.artifact;
  a = artifact_header(model);
  a.method = limit::Method::discrete_exact;
  a.pade_order = 0;
  a.tau_cr_s = smallest;
  a.omega_cr_rad_s = box.omega_rad_s;
  a.critical_mode = static_cast<std::uint16_t>(nearest_mode(model, box.omega_rad_s));
  a.margin_s = margin_s;
  a.dt_s = dt_s;
  certify_pure_delay(a);
  a.actuator_count = 2;
  a.actuator_tau_s = {};
  a.actuator_tau_s[0] = box.corner_s(0);
  a.actuator_tau_s[1] = box.corner_s(1);
  limit::seal(a);

  b.provenance["model_source"] = model.source;
  b.provenance["model_name"] = model.name;
  b.provenance["chosen"] = "per actuator: the corner of the largest box of delays inside the stable region (rths-analyze region, "
                           "discrete-exact at dt_s) along the direction";
  b.provenance["region"] = {{"direction", {direction(0), direction(1)}},
                            {"box_tau_s", {box.corner_s(0), box.corner_s(1)}},
                            {"interface_stories", region.interface_stories},
                            {"tau_cr_alone_s", {region.alone[0].tau_cr_s, region.alone[1].tau_cr_s}},
                            {"tau_cr_equal_s", region.equal.found ? nlohmann::json(region.equal.tau_cr_s) : nlohmann::json(nullptr)}};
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
  a.critical_mode = static_cast<std::uint16_t>(nearest_mode(model, r.omega_cr_rad_s));
  a.tau_cr_s = r.tau_cr_s;
  a.omega_cr_rad_s = r.omega_cr_rad_s;
  a.margin_s = margin_s;
  a.dt_s = loop.tick_s;
  const limit::LoopRates rates = limit::loop_rates(loop.substeps, loop.command_order, loop.target_latency_ticks);
  a.substeps = rates.substeps;
  a.command_order = rates.command_order;
  a.target_latency_ticks = rates.target_latency_ticks;
  certify_pure_delay(a);
  limit::seal(a);

  b.provenance["model_source"] = model.source;
  b.provenance["model_name"] = model.name;
  b.provenance["chosen"] = "multi-rate-lifted: tau_cr of the one-integration-step map of the multi-rate loop";
  b.provenance["integration_step_s"] = step;
  b.provenance["lifted_states"] = r.lifted_states;
  b.provenance["critical_mode_rule"] = "the frame mode whose natural frequency is nearest omega_cr (within 25 %)";
  return b;
}

LimitBuild build_rig_loop_limit(const FrameModel& model, const RigLoop& loop, double nominal_delay_s, double margin_s,
                                double tau_max_s) {
  if (!(nominal_delay_s >= 0.0) || !(nominal_delay_s < tau_max_s))
    throw std::invalid_argument("--nominal-delay-s must be in [0, tau_max) = [0, " + std::to_string(tau_max_s) + ") s (got " +
                                std::to_string(nominal_delay_s) + ")");
  const StableDelaySet set = rig_loop_stable_delays(model.stories, loop, tau_max_s);
  const auto& iv = set.intervals;
  char nominal_ms[32], tau_max_ms[32];
  std::snprintf(nominal_ms, sizeof nominal_ms, "%.4f ms", nominal_delay_s * 1e3);
  std::snprintf(tau_max_ms, sizeof tau_max_ms, "%.4f ms", tau_max_s * 1e3);
  std::size_t op = iv.size();
  for (std::size_t i = 0; i < iv.size(); ++i)
    if ((iv[i].first == 0.0 || iv[i].first < nominal_delay_s) && nominal_delay_s < iv[i].second) op = i;
  if (op == iv.size())
    throw LimitBuildError(std::string("the loop (compensation ") + compensation_name(loop.compensation) + ", actuator " +
                          model::to_string(loop.actuator.dynamics) + ") is unstable at the nominal delay " + nominal_ms +
                          ": its stable actuator delays up to " + tau_max_ms + " are " +
                          milliseconds(iv) + ". No limit can make it safe: choose another compensation, or the nominal delay");
  const auto& [lo, hi] = iv[op];
  if (hi >= set.searched_tau_max_s)
    throw LimitBuildError(std::string("the loop stays stable from the nominal delay ") + nominal_ms + " up to the search's limit " +
                          tau_max_ms + ": no edge to enforce (raise --tau-max-s)");
  // The firmware's own rule for "inside an interval less the margin" (check_for_arming).
  const limit::DelayInterval operating{lo, hi};
  if (!(margin_s >= 0.0) || limit::interval_holding(&operating, 1, margin_s, nominal_delay_s) != 0) {
    char why[240];
    std::snprintf(why, sizeof why,
                  "--margin-s must be >= 0 and leave the nominal delay %s inside the operating interval [%.4f, %.4f] ms "
                  "shrunk by it (got %.4f ms)",
                  nominal_ms, lo * 1e3, hi * 1e3, margin_s * 1e3);
    throw std::invalid_argument(why);
  }
  // At most kMaxStableIntervals, a run of them around the operating one: the delay leaves the
  // operating interval, and trips, before it could reach one further away.
  const std::size_t keep = std::min<std::size_t>(iv.size(), limit::kMaxStableIntervals);
  const std::size_t first = std::min(op > keep / 2 ? op - keep / 2 : 0, iv.size() - keep);
  const DelayEdge* upper = nullptr;
  for (const DelayEdge& e : set.edges)
    if (e.tau_s == hi) upper = &e;

  LimitBuild b;
  limit::LimitArtifact& a = b.artifact;
  a = artifact_header(model);
  a.lambda = loop.rates.lambda;
  a.method = limit::Method::rig_loop;
  a.pade_order = 0;
  a.tau_cr_s = hi;
  a.omega_cr_rad_s = upper != nullptr ? upper->omega_rad_s : 0.0;
  a.critical_mode = static_cast<std::uint16_t>(nearest_mode(model, a.omega_cr_rad_s));
  a.margin_s = margin_s;
  a.dt_s = loop.rates.tick_s;
  const limit::LoopRates rates =
      limit::loop_rates(loop.rates.substeps, loop.rates.command_order, loop.rates.target_latency_ticks);
  a.substeps = rates.substeps;
  a.command_order = rates.command_order;
  a.target_latency_ticks = rates.target_latency_ticks;
  a.compensation = model::normalised(loop.compensation);
  a.actuator = loop.actuator;
  a.nominal_delay_s = nominal_delay_s;
  a.interval_count = static_cast<std::uint8_t>(keep);
  a.stable_intervals = {};
  for (std::size_t i = 0; i < keep; ++i) a.stable_intervals[i] = {iv[first + i].first, iv[first + i].second};
  limit::seal(a);

  b.provenance["model_source"] = model.source;
  b.provenance["model_name"] = model.name;
  b.provenance["chosen"] = std::string(kRigLoopMethod) +
                           ": the stable intervals of the actuator's pure delay for the loop as the rig runs it "
                           "(compensation and actuator dynamics included); tau_cr is the operating interval's upper edge";
  b.provenance["searched_tau_max_s"] = set.searched_tau_max_s;
  b.provenance["stable_interval_count"] = iv.size();
  b.provenance["intervals_dropped"] = iv.size() - keep;
  b.provenance["integration_step_s"] = loop.rates.tick_s * loop.rates.substeps;
  b.provenance["critical_mode_rule"] = "the frame mode whose natural frequency is nearest omega_cr (within 25 %)";
  return b;
}

std::string write_limit_files(const LimitBuild& b, const FrameModel& model, const LimitFiles& where) {
  std::string header = where.header_path;
  if (header.empty()) header = std::filesystem::path(where.json_path).replace_extension(".hpp").string();
  if (std::filesystem::path(header).lexically_normal() == std::filesystem::path(where.json_path).lexically_normal())
    throw std::invalid_argument("the header and the limit JSON are the same file (" + where.json_path +
                                "); give the JSON another extension, or the header its own path");
  const std::string json_text = limit_to_json(b.artifact, b.provenance).dump(2) + "\n";
  const std::string header_text = limit_to_header(b.artifact, model.source, where.header_symbol);
  try {
    for (const std::string& p : {where.json_path, header}) {
      const auto parent = std::filesystem::path(p).parent_path();
      if (!parent.empty()) std::filesystem::create_directories(parent);
    }
    write_file_set({{where.json_path, json_text}, {header, header_text}});
  } catch (const std::exception& e) {
    throw LimitWriteError(e.what());
  }
  return header;
}

}  // namespace rths::analysis
