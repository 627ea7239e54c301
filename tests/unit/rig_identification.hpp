#pragma once
// The rig-mode emulation's own stability, identified from its free response: the independent
// check of the lifted loop models (multi-rate and rig loop). A 20 ms ground pulse, the interlock
// and the limits out of the way, then an AR model fitted to the first numerical floor's motion.

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "rig_emulator.hpp"
#include "rths/model/story.hpp"

namespace rths::test {

// The poles of an AR(order) model fitted by least squares to every `stride`-th sample of y from
// `start` on. A free response of a linear time-invariant sampled loop is a sum of its modes; once
// the fast ones have died out, the `order`/2 slowest pairs fit it exactly, and the poles are those
// modes' eigenvalues (to the power stride). The stride keeps the poles apart (conditioning).
inline Eigen::VectorXcd ar_poles(const std::vector<double>& y, std::size_t start, std::size_t stride, int order) {
  std::vector<double> s;
  for (std::size_t k = start; k < y.size(); k += stride) s.push_back(y[k]);
  const int n = static_cast<int>(s.size());
  Eigen::MatrixXd A(n - order, order);
  Eigen::VectorXd b(n - order);
  for (int k = order; k < n; ++k) {
    for (int i = 1; i <= order; ++i) A(k - order, i - 1) = s[static_cast<std::size_t>(k - i)];
    b(k - order) = s[static_cast<std::size_t>(k)];
  }
  const Eigen::VectorXd a = A.colPivHouseholderQr().solve(b);
  Eigen::MatrixXd companion = Eigen::MatrixXd::Zero(order, order);
  companion.row(0) = a.transpose();
  for (int i = 1; i < order; ++i) companion(i, i - 1) = 1.0;
  return companion.eigenvalues();
}

// log of the largest identified pole, per sample of y.
inline double identified_log_rho(const std::vector<double>& y, std::size_t start, std::size_t stride, int order) {
  return std::log(ar_poles(y, start, stride, order).cwiseAbs().maxCoeff()) / static_cast<double>(stride);
}

// The rig-mode emulation (firmware controller, single rate at dt, RK4 specimen behind a pure
// delay) after a 20 ms ground pulse, interlock and limits out of the way. `base` sets what the run
// adds to that (compensation, actuator dynamics); its ground, limits and duration are replaced.
inline sim::RigRun rig_pulse_run(const std::vector<model::Story>& stories, double dt, double tau, double duration,
                                 int rk4_substeps = 16, const sim::RigOptions& base = {}) {
  sim::RigOptions o = base;
  o.dt_s = dt;
  o.actuator.delay_s = tau;
  o.duration_s = duration;
  o.specimen_rk4_steps = rk4_substeps;
  o.controller.interlock = false;
  o.controller.envelope.stroke_m = 1e6;
  o.controller.force_limit_N = 1e12;
  o.controller.ramp_time_s = 0.0;
  o.ground = [](double t) { return t < 0.02 ? 1.0 : 0.0; };
  sim::RigRun run = sim::run_rig_mode(stories, o);
  if (!run.error.empty()) throw std::runtime_error("rig emulation refused: " + run.error);
  return run;
}

// The first numerical floor's displacement per tick of rig_pulse_run(), up to the end of the record.
inline std::vector<double> rig_free_response(const std::vector<model::Story>& stories, double dt, double tau, double duration,
                                             int rk4_substeps = 16, const sim::RigOptions& base = {}) {
  const sim::RigRun run = rig_pulse_run(stories, dt, tau, duration, rk4_substeps, base);
  std::vector<double> y;
  const long end = std::lround(duration / dt);
  for (long k = 0; k < end; ++k) y.push_back(run.numerical_m[static_cast<std::size_t>(k)](0));
  return y;
}

// The rig's own growth per tick: its free response identified with one AR pole pair per floor,
// from 0.5 s on, sampled every ~4 ms.
inline double rig_log_rho(const std::vector<model::Story>& stories, double dt, double tau, int rk4_substeps = 16,
                          const sim::RigOptions& base = {}) {
  const std::vector<double> y = rig_free_response(stories, dt, tau, 2.5, rk4_substeps, base);
  const std::size_t stride = std::max<std::size_t>(1, static_cast<std::size_t>(std::lround(0.004 / dt)));
  return identified_log_rho(y, static_cast<std::size_t>(std::lround(0.5 / dt)), stride, 2 * static_cast<int>(stories.size()));
}

}  // namespace rths::test
