#include "stable_delays_report.hpp"

#include <cstdio>

#include "model_file.hpp"

namespace rths::analysis {

namespace {
// Why a set has no tau_cr (the first interval's upper edge), in the words of the other methods.
std::string no_tau_cr_reason(const StableDelaySet& set) {
  char text[160];
  if (set.intervals.empty()) {
    std::snprintf(text, sizeof text, "unstable for every delay up to %.6g s (the searched limit)", set.searched_tau_max_s);
  } else if (set.intervals.front().first > 0.0) {
    std::snprintf(text, sizeof text, "unstable without delay: stable from %.6g s", set.intervals.front().first);
  } else {
    std::snprintf(text, sizeof text, "stable for every delay up to %.6g s (the searched limit)", set.searched_tau_max_s);
  }
  return text;
}
}  // namespace

nlohmann::json rig_loop_to_json(const RigLoop& loop, const StableDelaySet& set) {
  nlohmann::json j;
  j["method"] = kRigLoopMethod;
  j["compensation"] = compensation_name(loop.compensation);
  j["compensated_delay_s"] = loop.compensation.mode == control::CompensationMode::polynomial
                                 ? nlohmann::json(loop.compensation.compensated_delay_s)
                                 : nlohmann::json(nullptr);
  j["actuator"] = actuator_to_json(loop.actuator);
  j["dt_s"] = loop.rates.tick_s;
  j["substeps"] = loop.rates.substeps;
  j["lambda"] = loop.rates.lambda;
  const double tau_cr = set.tau_cr_s();
  const bool has_tau_cr = tau_cr > 0.0 && set.intervals.front().second < set.searched_tau_max_s;
  j["tau_cr_s"] = has_tau_cr ? nlohmann::json(tau_cr) : nlohmann::json(nullptr);
  j["reason"] = has_tau_cr ? nlohmann::json(nullptr) : nlohmann::json(no_tau_cr_reason(set));
  nlohmann::json iv = nlohmann::json::array();
  for (const auto& [lo, hi] : set.intervals) iv.push_back({lo, hi});
  j["stable_delay_intervals_s"] = iv;
  nlohmann::json edges = nlohmann::json::array();
  for (const DelayEdge& e : set.edges)
    edges.push_back({{"tau_s", e.tau_s},
                     {"omega_rad_s", e.omega_rad_s},
                     {"direction", e.destabilising ? "destabilising" : "stabilising"}});
  j["edges"] = edges;
  j["searched_tau_max_s"] = set.searched_tau_max_s;
  j["rho_at_zero"] = set.rho_at_zero;
  return j;
}

std::string rig_loop_table_lines(const RigLoop& loop, const StableDelaySet& set) {
  std::string out;
  char line[320];
  char tau[32] = "none", omega[32] = "-", dt[32];
  std::snprintf(dt, sizeof dt, "%.6g", loop.rates.tick_s);
  const double tau_cr = set.tau_cr_s();
  if (tau_cr > 0.0 && set.intervals.front().second < set.searched_tau_max_s) {
    std::snprintf(tau, sizeof tau, "%.4f", tau_cr * 1e3);
    std::snprintf(omega, sizeof omega, "%.3f", set.edges.front().omega_rad_s);
  }
  std::string what = compensation_name(loop.compensation);
  if (loop.compensation.mode == control::CompensationMode::polynomial) {
    char c[48];
    std::snprintf(c, sizeof c, " at %.4g ms", loop.compensation.compensated_delay_s * 1e3);
    what += c;
  }
  what += std::string(", actuator ") + model::to_string(loop.actuator.dynamics);
  if (set.tau_cr_s() == 0.0 || set.intervals.front().second >= set.searched_tau_max_s) what += ": " + no_tau_cr_reason(set);
  std::snprintf(line, sizeof line, "%-17s %5s %12s %12s %15s %14s  %s\n", kRigLoopMethod, "-", dt, tau, omega, "-",
                what.c_str());
  out += line;
  std::string iv = "  stable actuator delays [ms]:";
  if (set.intervals.empty()) iv += " none";
  for (const auto& [lo, hi] : set.intervals) {
    char s[64];
    std::snprintf(s, sizeof s, " [%.4f, %.4f]", lo * 1e3, hi * 1e3);
    iv += s;
  }
  std::snprintf(line, sizeof line, " (searched to %.4g ms)\n", set.searched_tau_max_s * 1e3);
  out += iv + line;
  for (const DelayEdge& e : set.edges) {
    std::snprintf(line, sizeof line, "  edge %.4f ms at %.3f rad/s, %s\n", e.tau_s * 1e3, e.omega_rad_s,
                  e.destabilising ? "destabilising" : "stabilising");
    out += line;
  }
  return out;
}

nlohmann::json compensated_band_to_json(const RigLoop& loop, const CompensatedDelayBand& band, const LiftedLoop::Mode& mode,
                                        double rho) {
  const bool adaptive = loop.compensation.mode == control::CompensationMode::adaptive;
  nlohmann::json j;
  j["tau_a_s"] = band.tau_a_s;
  j["stable"] = band.stable;
  j["rho"] = rho;
  j["omega_rad_s"] = mode.omega_rad_s;
  j["compensated_delay_band_s"] = band.stable ? nlohmann::json({band.lo_s, band.hi_s}) : nlohmann::json(nullptr);
  j["estimate_error_band_s"] = band.stable && adaptive ? nlohmann::json({band.lo_s - band.centre_s, band.hi_s - band.centre_s})
                                                       : nlohmann::json(nullptr);
  nlohmann::json edges = nlohmann::json::array();
  if (band.lo_edge_found) edges.push_back({{"tau_c_s", band.lo_edge.tau_s}, {"omega_rad_s", band.lo_edge.omega_rad_s}, {"side", "low"}});
  if (band.hi_edge_found) edges.push_back({{"tau_c_s", band.hi_edge.tau_s}, {"omega_rad_s", band.hi_edge.omega_rad_s}, {"side", "high"}});
  j["band_edges"] = edges;
  j["searched_tau_c_max_s"] = band.tau_c_max_s;
  return j;
}

std::string compensated_band_table_lines(const RigLoop& loop, const CompensatedDelayBand& band, const LiftedLoop::Mode& mode,
                                         double rho) {
  char line[320];
  if (!band.stable) {
    std::snprintf(line, sizeof line, "  at actuator delay %.4f ms: unstable (rho %.6g per step, %.3f rad/s)\n", band.tau_a_s * 1e3,
                  rho, mode.omega_rad_s);
    return line;
  }
  std::string out;
  std::snprintf(line, sizeof line, "  at actuator delay %.4f ms: stable (rho %.6g); compensated delay may be %.4f .. %.4f ms", band.tau_a_s * 1e3,
                rho, band.lo_s * 1e3, band.hi_s * 1e3);
  out += line;
  if (loop.compensation.mode == control::CompensationMode::adaptive) {
    std::snprintf(line, sizeof line, " (delay estimate error %+.4f .. %+.4f ms)", (band.lo_s - band.centre_s) * 1e3,
                  (band.hi_s - band.centre_s) * 1e3);
    out += line;
  }
  out += "\n";
  return out;
}

}  // namespace rths::analysis
