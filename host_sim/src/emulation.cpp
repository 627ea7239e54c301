#include "emulation.hpp"

#include <cmath>
#include <limits>
#include <sstream>

#include "frame_matrices.hpp"
#include "run_evaluation.hpp"

namespace rths::sim {
namespace {

// Floor displacements (all floors, ground up) per sample, whatever the mode.
struct Histories {
  std::vector<double> t, ag;
  std::vector<Eigen::VectorXd> floors;
  bool diverged = false;
  RigRun rig;  // rig and bus mode
};

Histories run_once(const EmulationRequest& req, double delay_s, double dt, double duration, double limit_m) {
  Histories h;
  auto ground = [&](double t) { return accel_at(req.ground, t); };
  if (req.mode == EmulationMode::paper) {
    const analysis::FrameMatrices f = analysis::assemble_frame(req.model.stories);
    const PaperRun r = run_paper_mode(f, dt, req.model.integration.lambda, delay_s, ground, duration, limit_m);
    h.t = r.time_s;
    h.ag = r.ground_accel_mps2;
    h.floors = r.displacement_m;
    h.diverged = r.diverged;
    return h;
  }
  RigOptions o;
  o.dt_s = dt;
  o.lambda = req.model.integration.lambda;
  o.actuator.delay_s = delay_s;
  if (!req.delays_s.empty()) {
    o.actuator.delays_s = req.delays_s;
    o.actuator.delay_s = req.delays_s.front();
  }
  static_cast<model::Actuator&>(o.actuator) = req.actuator;
  o.duration_s = duration;
  o.controller = req.controller;
  o.controller.actuator = req.actuator;  // the controller declares the actuator the rig has
  o.limit = req.limit ? &*req.limit : nullptr;
  o.scalar = req.scalar;
  o.ground = ground;
  o.specimen = req.specimen_as_built;
  o.progress = req.progress;
  if (req.mode == EmulationMode::bus) {
    BusOptions b;
    b.rig = o;
    b.protocol.scaling = req.bus_scaling;
    b.node.sample_lead_s = req.sample_lead_s;
    b.log = req.can_log;
    h.rig = run_bus_mode(req.model.stories, b);
  } else {
    h.rig = run_rig_mode(req.model.stories, o);
  }
  h.t = h.rig.time_s;
  h.ag = h.rig.ground_accel_mps2;
  // Reassemble every floor: numerical floors from the controller, physical ones from the specimen.
  const auto& st = req.model.stories;
  for (std::size_t k = 0; k < h.t.size(); ++k) {
    Eigen::VectorXd x(static_cast<Eigen::Index>(st.size()));
    int in = 0, ip = 0;
    for (std::size_t j = 0; j < st.size(); ++j)
      x(static_cast<Eigen::Index>(j)) = st[j].mass_from == model::Substructure::numerical ? h.rig.numerical_m[k](in++)
                                                                                        : h.rig.physical_m[k](ip++);
    h.floors.push_back(x);
    if (x.cwiseAbs().maxCoeff() > limit_m) h.diverged = true;
  }
  return h;
}

}  // namespace

EmulationResult emulate(const EmulationRequest& req) {
  EmulationResult res;
  const double dt = req.dt_s > 0.0 ? req.dt_s : req.model.integration.dt_s;
  const double duration = req.ground.duration_s();
  const std::size_t floors = req.model.stories.size();
  if (!req.specimen_as_built.empty() && req.mode != EmulationMode::rig) {
    res.error = "a specimen as built other than the model runs in rig mode only";
    return res;
  }

  // The target: the same run without delay (paper mode; the rig's integrator is the same).
  const PaperRun target = no_delay_reference(req.model, req.ground, dt);
  Eigen::VectorXd target_peak = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(floors));
  for (const auto& x : target.displacement_m) target_peak = target_peak.cwiseMax(x.cwiseAbs());
  const double limit_m = req.divergence_factor * std::max(target_peak.maxCoeff(), 1e-12);

  const Histories run = run_once(req, req.delay_s, dt, duration, limit_m);
  const bool rig = req.mode != EmulationMode::paper;  // the firmware controller ran: a RigRun
  if (rig && !run.rig.error.empty()) {
    res.error = run.rig.error;
    return res;
  }

  Eigen::VectorXd peak = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(floors));
  double err2 = 0.0, ref2 = 0.0, divergence_time = -1.0;
  for (std::size_t k = 0; k < run.floors.size(); ++k) {
    peak = peak.cwiseMax(run.floors[k].cwiseAbs());
    if (divergence_time < 0.0 && run.floors[k].cwiseAbs().maxCoeff() > limit_m) divergence_time = run.t[k];
    if (k < target.displacement_m.size() && run.t[k] <= duration + 1e-12) {
      err2 += (run.floors[k] - target.displacement_m[k]).squaredNorm();
      ref2 += target.displacement_m[k].squaredNorm();
    }
  }
  nlohmann::json& s = res.summary;
  s = analysis::provenance_json("rths-sim", &req.model);
  s["mode"] = req.mode == EmulationMode::paper ? "paper" : req.mode == EmulationMode::rig ? "rig" : "bus";
  s["dt_s"] = dt;
  s["delay_s"] = req.delay_s;
  if (!req.delays_s.empty()) s["delays_s"] = req.delays_s;
  s["duration_s"] = duration;
  s["excitation"] = req.ground.source;
  s["stable"] = !run.diverged;
  s["divergence_limit_m"] = limit_m;
  s["divergence_time_s"] = divergence_time >= 0.0 ? nlohmann::json(divergence_time) : nlohmann::json(nullptr);
  s["peak_abs_disp_m"] = std::vector<double>(peak.data(), peak.data() + peak.size());
  s["no_delay_peak_abs_disp_m"] = std::vector<double>(target_peak.data(), target_peak.data() + target_peak.size());
  // RMS over every floor and sample of (run - no-delay run), over the RMS of the no-delay run.
  s["rms_error_vs_target_ratio"] = ref2 > 0.0 ? std::sqrt(err2 / ref2) : 0.0;
  const bool tripped = rig && run.rig.final_state == control::State::tripped;
  s["tripped"] = tripped;
  s["trip_reason"] = tripped ? nlohmann::json(control::to_string(run.rig.trip_reason)) : nlohmann::json(nullptr);
  s["trip_time_s"] = tripped ? nlohmann::json(run.rig.trip_time_s) : nlohmann::json(nullptr);
  if (rig) {
    s["final_state"] = control::to_string(run.rig.final_state);
    s["controller_scalar"] = req.scalar == ControllerScalar::float32        ? "float"
                             : req.scalar == ControllerScalar::fixed_q31_32 ? "q31.32"
                                                                             : "double";
    s["final_residual_delay_s"] = run.rig.residual_delay_s.empty() ? 0.0 : run.rig.residual_delay_s.back();
    s["substeps"] = req.controller.substeps;
    s["integration_step_s"] = dt * req.controller.substeps;
    if (req.controller.substeps > 1) {
      s["command_order"] = req.controller.command_order;
      s["target_latency_ticks"] = req.controller.target_latency_ticks;
    }
  }
  if (req.mode == EmulationMode::bus) {
    s["force_lsb_n"] = req.bus_scaling.force_lsb_n;
    s["displacement_lsb_m"] = req.bus_scaling.displacement_lsb_m;
    s["sample_lead_s"] = req.sample_lead_s;
  }

  // The benchmark's criteria and the spectra (run_evaluation.hpp), from the same histories.
  RunRecord record;
  record.interfaces = imposed_floors(req.model.stories);
  record.time_s = run.t;
  record.ground_accel_mps2 = run.ag;
  record.floors_m.assign(floors, std::vector<double>(run.t.size()));
  for (std::size_t k = 0; k < run.t.size(); ++k)
    for (std::size_t f = 0; f < floors; ++f) record.floors_m[f][k] = run.floors[k](static_cast<Eigen::Index>(f));
  set_reference(record, target.displacement_m);
  if (rig) {
    record.actuators.assign(static_cast<std::size_t>(run.rig.actuators), {});
    for (std::size_t j = 0; j < record.actuators.size(); ++j)
      for (std::size_t k = 0; k < run.t.size(); ++k) {
        const auto i = static_cast<Eigen::Index>(j);
        record.actuators[j].target_m.push_back(run.rig.target_m[k](i));
        record.actuators[j].command_m.push_back(run.rig.command_m[k](i));
        record.actuators[j].measured_m.push_back(run.rig.measured_m[k](i));
        record.actuators[j].delay_estimate_s.push_back(run.rig.actuator_delay_s[k](i));
      }
    record.energy_injected_J = run.rig.energy_injected_J;
    record.energy_window_ratio = run.rig.energy_window_ratio;
  }
  if (tripped) record.trip_time_s = run.rig.trip_time_s, record.trip_reason = control::to_string(run.rig.trip_reason);
  if (divergence_time >= 0.0) record.divergence_time_s = divergence_time;
  s["evaluation"] = evaluation_summary(record, req.limit ? &*req.limit : nullptr);

  std::ostringstream csv;
  csv.precision(9);
  csv << "time_s,ground_accel_mps2";
  for (std::size_t j = 1; j <= floors; ++j) csv << ",x" << j << "_m";
  const int R = rig ? run.rig.actuators : 0;
  for (int j = 1; j <= R; ++j) csv << ",target" << j << "_m,command" << j << "_m,measured" << j << "_m,force" << j << "_N";
  if (rig) csv << ",residual_delay_s";
  for (int j = 1; j <= R; ++j) csv << ",actuator_delay" << j << "_s";
  for (std::size_t j = 1; j <= floors; ++j) csv << ",no_delay_x" << j << "_m";
  if (rig) csv << ",energy_injected_J,energy_window_ratio";
  csv << "\n";
  for (std::size_t k = 0; k < run.floors.size(); ++k) {
    csv << run.t[k] << ',' << run.ag[k];
    for (Eigen::Index j = 0; j < run.floors[k].size(); ++j) csv << ',' << run.floors[k](j);
    for (int j = 0; j < R; ++j)
      csv << ',' << run.rig.target_m[k](j) << ',' << run.rig.command_m[k](j) << ',' << run.rig.measured_m[k](j) << ','
          << run.rig.force_N[k](j);
    if (rig) csv << ',' << run.rig.residual_delay_s[k];
    for (int j = 0; j < R; ++j) csv << ',' << run.rig.actuator_delay_s[k](j);
    // The same run without delay, where it has the sample (it has no ramp home after the record).
    for (std::size_t j = 0; j < floors; ++j) {
      csv << ',';
      if (k < target.displacement_m.size()) csv << target.displacement_m[k](static_cast<Eigen::Index>(j));
    }
    if (rig) {  // the ratio is empty until a window closed with dissipation
      csv << ',' << run.rig.energy_injected_J[k] << ',';
      if (std::isfinite(run.rig.energy_window_ratio[k])) csv << run.rig.energy_window_ratio[k];
    }
    csv << "\n";
  }
  res.csv = csv.str();
  return res;
}

}  // namespace rths::sim
