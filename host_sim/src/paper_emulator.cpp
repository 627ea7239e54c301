#include "paper_emulator.hpp"

#include <cmath>

namespace rths::sim {

PaperRun run_paper_mode(const analysis::FrameMatrices& f, double dt, double lambda, double delay_s,
                        const std::function<double(double)>& ground, double duration_s, double divergence_limit_m) {
  const Eigen::Index n = f.M.rows();
  const Eigen::MatrixXd alpha =
      (2.0 * lambda * f.M + lambda * dt * f.C + 2.0 * dt * dt * f.K).partialPivLu().solve(2.0 * lambda * f.M);
  const Eigen::MatrixXd minv = f.M.inverse();
  const Eigen::VectorXd r = Eigen::VectorXd::Ones(n);

  PaperRun run;
  run.dt_s = dt;
  Eigen::VectorXd d = Eigen::VectorXd::Zero(n), v = d, a = d;
  std::vector<Eigen::VectorXd> y;  // C2 v + K2 d per step, the delay line
  const double lag = delay_s / dt;
  const long steps = std::lround(duration_s / dt);
  y.reserve(static_cast<std::size_t>(steps) + 1);

  auto record = [&](double t, double ag, const Eigen::VectorXd& delayed) {
    run.time_s.push_back(t);
    run.ground_accel_mps2.push_back(ag);
    run.displacement_m.push_back(d);
    run.delayed_force_N.push_back(delayed);
  };
  y.push_back(f.C2 * v + f.K2 * d);
  const double ag0 = ground(0.0);
  a = -r * ag0;  // at rest: M a = -M r ag
  record(0.0, ag0, Eigen::VectorXd::Zero(n));

  for (long k = 1; k <= steps; ++k) {
    const double t = static_cast<double>(k) * dt;
    const Eigen::VectorXd dv = dt * (alpha * a);
    d = d + dt * v + dt * dt * (alpha * a);
    v = v + dv;
    y.push_back(f.C2 * v + f.K2 * d);
    // The delayed force at t - tau: `lag` samples back from the newest, zero before the start.
    Eigen::VectorXd delayed = Eigen::VectorXd::Zero(n);
    const double age = lag;
    const double newest = static_cast<double>(y.size() - 1);
    if (age <= newest) {
      const long i = static_cast<long>(std::floor(newest - age));
      const double frac = (newest - age) - static_cast<double>(i);
      delayed = y[static_cast<std::size_t>(i)];
      if (frac > 0.0) delayed += frac * (y[static_cast<std::size_t>(i) + 1] - y[static_cast<std::size_t>(i)]);
    }
    const double ag = ground(t);
    a = -r * ag - minv * (f.C1 * v + f.K1 * d + delayed);
    record(t, ag, delayed);
    if (!d.allFinite() || d.cwiseAbs().maxCoeff() > divergence_limit_m) {
      run.diverged = true;
      break;
    }
  }
  return run;
}

}  // namespace rths::sim

namespace rths::sim {

PaperRun no_delay_reference(const analysis::FrameModel& model, const GroundMotion& ground, double dt_s) {
  return run_paper_mode(analysis::assemble_frame(model.stories), dt_s, model.integration.lambda, 0.0,
                        [&](double t) { return accel_at(ground, t); }, ground.duration_s(), 1e9);
}

}  // namespace rths::sim
