#pragma once
// The compensation stability chart: stable or unstable over the (tau_c, tau_a) plane, the delay
// the controller compensates against the actuator's actual delay, for each polynomial order
// (poly:0..3), from the rig-loop method's map (lifted_loop.hpp). The line tau_a = tau_c is exact
// compensation (what adaptive converges to); tau_a = tau_cr is the uncompensated loop's edge.

#include <array>
#include <string>
#include <vector>

#include "lifted_loop.hpp"
#include "model_file.hpp"
#include "output_dir.hpp"

namespace rths::analysis {

struct StabilityChart {
  std::vector<double> tau_s;  // the grid of both axes: 0 .. tau_max, `points` values
  // rho[order][i_c * points + i_a]: spectral radius of the loop map at tau_c = tau_s[i_c],
  // tau_a = tau_s[i_a] (< 1 stable).
  std::array<std::vector<double>, control::kMaxExtrapolationOrder + 1> rho;
  double tau_cr_s = 0.0;  // the uncompensated rig loop's tau_cr (0: none within tau_max)
  RigLoop loop;           // rates and actuator (compensation varies over the chart)
};

// Preconditions: points in 2..1000, tau_max_s > 0. Throws as LiftedLoop(). Cost: 3 points^2 + points
// maps (poly:0 does not depend on tau_c), each O(s^3), s = the map's states at tau_a.
StabilityChart stability_chart(const std::vector<model::Story>& stories, const RigLoop& loop, double tau_max_s, int points);

// stability_chart_polyN.csv (tau_c_s, tau_a_s, rho, stable) and its gnuplot script
// stability_chart_polyN.gp (PNG stability_chart_polyN.png) for N = 0..3.
OutputFiles stability_chart_outputs(const FrameModel& model, const StabilityChart& chart);
std::vector<std::string> stability_chart_plot_scripts();

}  // namespace rths::analysis
