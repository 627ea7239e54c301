#pragma once
// Parametric study of the 2-DOF split (the paper's Figs. 20-21): tau_cr of every method over
// frequency ratio A, damping ratio, time step and the numerical story's frequency w_n.

#include <functional>
#include <vector>

#include "critical_delay.hpp"
#include "output_dir.hpp"
#include "generated_models.hpp"

namespace rths::analysis {

struct SweepOptions {
  std::vector<double> ratios{0.5, 1.0, 2.0, 4.0};
  std::vector<double> zetas{0.01, 0.044, 0.1};
  std::vector<double> dts{0.001, 0.005, 0.01};
  double omega_min = 1.0, omega_max = 314.0;  // rad/s, log-spaced
  int points = 150;
  double mass_ratio = 1.0;
  double lambda = 4.0;
  int pade_order = 1;
  bool trace_modes = false;  // name the critical mode (continuation; ~10x the cost)
};

struct SweepRow {
  double ratio = 0.0, zeta = 0.0, omega_n = 0.0;
  CriticalDelayResult result;  // result.method says the method and dt
};

// Calls progress(done, total) after each (A, zeta, w_n) point.
std::vector<SweepRow> run_sweep(const SweepOptions& opt,
                                const std::function<void(std::size_t, std::size_t)>& progress = {});

OutputFiles sweep_outputs(const SweepOptions& opt, const std::vector<SweepRow>& rows);
std::vector<std::string> sweep_plot_scripts();

}  // namespace rths::analysis
