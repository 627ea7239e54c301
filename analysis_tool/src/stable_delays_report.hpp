#pragma once
// The rig-loop method's result as a `critical-delay` results[] entry (JSON) and as table lines.

#include <nlohmann/json.hpp>
#include <string>

#include "stable_delays.hpp"

namespace rths::analysis {

// method "rig-loop"; compensation, compensated_delay_s (null for none and adaptive), actuator,
// dt_s, substeps, lambda, tau_cr_s (the first interval's upper edge when it starts at 0 and ends
// before the search's limit, else null, and then reason says why), stable_delay_intervals_s ([lo, hi] ascending), edges (tau_s, omega_rad_s, direction),
// searched_tau_max_s, rho_at_zero.
nlohmann::json rig_loop_to_json(const RigLoop& loop, const StableDelaySet& set);

// The band of compensated delays at one actual delay (--actuator-delay-s), added to the rig-loop
// entry as "at_actuator_delay": tau_a_s, stable, rho and omega_rad_s (the dominant mode there),
// compensated_delay_band_s [lo, hi] (null when unstable), estimate_error_band_s (adaptive:
// [lo - tau_a, hi - tau_a], else null), band_edges (tau_c_s, omega_rad_s, side "low"/"high").
nlohmann::json compensated_band_to_json(const RigLoop& loop, const CompensatedDelayBand& band, const LiftedLoop::Mode& mode,
                                        double rho);
std::string compensated_band_table_lines(const RigLoop& loop, const CompensatedDelayBand& band, const LiftedLoop::Mode& mode,
                                         double rho);

// One line in the critical-delay table's columns, then the stable intervals and their edges.
std::string rig_loop_table_lines(const RigLoop& loop, const StableDelaySet& set);

}  // namespace rths::analysis
