#pragma once
// Builds the limit artifact for a model: the smaller of the discrete-pade and discrete-exact
// critical delays at the controller's time step, the lifted multi-rate loop's, or, for a loop with
// compensation or actuator dynamics, the rig loop's stable intervals.

#include <optional>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "critical_delay.hpp"
#include "model_file.hpp"
#include "multi_rate.hpp"
#include "stable_delays.hpp"
#include "rths/limit/limit_artifact.hpp"

namespace rths::analysis {

struct LimitBuild {
  limit::LimitArtifact artifact{};          // sealed
  std::vector<CriticalDelayResult> results;  // both discrete methods
  nlohmann::json provenance;
};

class LimitBuildError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Preconditions: dt_s > 0. Throws LimitBuildError when no critical delay exists (the loop is
// stable for every delay, or unstable without delay); std::invalid_argument when margin_s is
// not in [0, tau_cr).
LimitBuild build_limit(const FrameModel& model, double dt_s, double margin_s, int pade_order);
// build_limit with tau_cr_s in place of the nominal model's (given: a percentile of the tau_cr
// distribution, `limit --percentile`); the method, omega_cr and critical mode stay the nominal
// model's, and extra_provenance is added to the provenance (the distribution and the seed).
LimitBuild build_limit_at(const FrameModel& model, double dt_s, double margin_s, int pade_order, std::optional<double> tau_cr_s,
                          const nlohmann::json& extra_provenance);

// The limit of a multi-rate loop (loop.substeps > 1, or 1 for the lifted single-rate figure):
// tau_cr of the lifted model (multi_rate.hpp), method multi_rate_lifted, dt_s = loop.tick_s and
// the loop's rates, so that only a controller running that loop arms with it. critical_mode is
// the frame's mode whose natural frequency is nearest omega_cr (0 if none is within 25 %).
// Throws as build_limit, and std::invalid_argument for a bad loop.
LimitBuild build_multi_rate_limit(const FrameModel& model, const MultiRateLoop& loop, double margin_s);

// The limit of the rig loop (stable_delays.hpp): method rig_loop, the loop's rates, compensation
// and actuator, the stable intervals of the actuator's pure delay up to tau_max_s (at most
// limit::kMaxStableIntervals: those nearest the operating one), nominal_delay_s and the margin.
// tau_cr_s and omega_cr are the operating interval's upper edge, critical_mode as for the
// multi-rate limit. Throws LimitBuildError when the loop is unstable at the nominal delay (the
// message lists the stable intervals) or stable up to tau_max_s above it (no edge to enforce);
// std::invalid_argument when the margin does not fit inside the operating interval around the
// nominal delay, and as rig_loop_stable_delays.
LimitBuild build_rig_loop_limit(const FrameModel& model, const RigLoop& loop, double nominal_delay_s, double margin_s,
                                double tau_max_s);

// The limit of several actuators with their own delays (delay_region.hpp): discrete-exact at dt_s,
// a threshold per actuator from the largest box of delays inside the stable region along
// `direction` (its corner; the margin is taken off each at run time), tau_cr_s the smallest of
// them, omega_cr where the box stops, critical_mode as for the multi-rate limit. Throws
// std::invalid_argument for a frame without exactly two actuators or a margin not below every
// corner, and LimitBuildError when the region has no edge in that direction.
LimitBuild build_region_limit(const FrameModel& model, double dt_s, double margin_s, const Eigen::Vector2d& direction);

// Where a limit is written: the JSON and the C++ header, one set (write_file_set): a failure
// leaves both files as they were, and two runs never mix their halves.
struct LimitFiles {
  std::string json_path;
  std::string header_path;                   // "": json_path with extension .hpp
  std::string header_symbol = "kLimitArtifact";  // rths::generated::NAME
};

class LimitWriteError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Writes b's artifact (limit_to_json with its provenance, limit_to_header) and creates the parent
// directories. Returns the header's path. Throws std::invalid_argument when the two paths name the
// same file, LimitWriteError when a file cannot be written.
std::string write_limit_files(const LimitBuild& b, const FrameModel& model, const LimitFiles& where);

}  // namespace rths::analysis
