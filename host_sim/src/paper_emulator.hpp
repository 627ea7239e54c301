#pragma once
// Paper mode: the whole partitioned frame integrated with Gui-lambda (the whole frame's C and K
// in alpha), the delayed part of the restoring force, C2 v + K2 d, taken from a delay line at
// t+ - tau. This is the analysis tool's discrete model run in the time domain, as in the
// paper's numerical verification. Fractional delays interpolate linearly between samples.

#include <Eigen/Dense>
#include <functional>
#include <vector>

#include "excitation.hpp"
#include "frame_matrices.hpp"
#include "model_file.hpp"

namespace rths::sim {

struct PaperRun {
  double dt_s = 0.0;
  std::vector<double> time_s;
  std::vector<double> ground_accel_mps2;
  std::vector<Eigen::VectorXd> displacement_m;   // every floor, relative to the ground
  std::vector<Eigen::VectorXd> delayed_force_N;  // C2 v + K2 d as the numerical floors receive it
  bool diverged = false;                         // stopped early: |x| exceeded the divergence limit
};

// ground(t) gives the ground acceleration [m/s^2]. Runs until duration_s, or until any |x|
// exceeds divergence_limit_m. Preconditions: dt_s > 0, lambda > 0, delay_s >= 0.
PaperRun run_paper_mode(const analysis::FrameMatrices& f, double dt_s, double lambda, double delay_s,
                        const std::function<double(double)>& ground, double duration_s, double divergence_limit_m);

// The reference every evaluation compares a run with (run_evaluation.hpp): the same excitation on
// the whole frame, the specimen as modelled, with no delay, at the run's tick dt_s, over the
// record. One definition for rths-sim, rths-controller and the replay of a log.
PaperRun no_delay_reference(const analysis::FrameModel& model, const GroundMotion& ground, double dt_s);

}  // namespace rths::sim
