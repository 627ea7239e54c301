#pragma once
// Two actuators with their own delays: the stable region of a frame with two interface stories
// in the plane of the delays (tau1, tau2), and the largest box of per-actuator delays inside it
// (rths-analyze region).
//
// With H = diag(h1, h2), h_j = e^{-j w tau_j} (the exact delay; continuous or discrete loop), a
// closed-loop root on the boundary at frequency w needs
//   det(I + H G) = 1 + h1 a + h2 (b + h1 c) = 0,   G = R P^{-1} U at the boundary point,
// a = G11, b = G22, c = det G (loop_model.hpp). Solving for h2 and asking |h2| = 1 gives
//   cos(theta1 - arg v) = -K / (2 |v|),   v = a - c conj(b),   K = 1 + |a|^2 - |b|^2 - |c|^2:
// each w of the crossing set (|K| <= 2|v|) has two phase pairs (theta1, theta2), one per branch,
// and each pair is the crossing points tau_j = (theta_j + 2 pi k_j) / w, k_j integers (the
// stability crossing curves of Gu, Niculescu & Chen, J. Math. Anal. Appl. 311 (2005)).
//
// The boundary of the region that holds the origin is traced along rays: on the ray at angle
// alpha the first crossing point, found as a sign change of tau2 cos(alpha) - tau1 sin(alpha)
// along w on a branch and refined by bisection in w. The intercepts (alpha = 0 and 90 degrees)
// are the single-actuator tau_cr with the other actuator's delay at zero.
//
// The largest box [0, t d1] x [0, t d2] along a direction d > 0: the box of delays grows from the
// origin (stable) and loses stability at the first t at which it holds a crossing point, which is
//   t* = min over the crossing points of max_j theta_j / (w d_j),   theta_j wrapped to [0, 2 pi)
// (the smallest delays with those phases).

#include <Eigen/Dense>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "critical_delay.hpp"
#include "model_file.hpp"
#include "output_dir.hpp"

namespace rths::analysis {

// The frame with interface `j` (0-based column of U) undelayed: its force moved into K1 and C1,
// the others still behind the delay. Precondition: 0 <= j < f.interfaces(), f.interfaces() >= 2.
FrameMatrices with_interface_undelayed(const FrameMatrices& f, int j);

struct RegionOptions {
  double tau_max_s = 0.0;  // the rays are searched to this |tau|; 0: 3 x the largest intercept
  int rays = 721;          // from 0 to 90 degrees
  int frequencies = 20000; // the crossing set's log grid
};

struct RegionPoint {
  double alpha_rad = 0.0;        // the ray's angle from the tau1 axis
  double tau1_s = 0.0, tau2_s = 0.0;
  double omega_rad_s = 0.0;      // the frequency the root crosses at
};

// One crossing curve in the phases, sampled on the crossing set's grid: over one interval of the
// set, the + branch up in w and the - branch back down, joined at the interval's ends (where
// the two branches meet), the phases unwrapped along it.
struct CrossingCurve {
  std::vector<double> omega_rad_s, theta1_rad, theta2_rad;
  std::vector<int> branch;  // 0: theta1 = arg v + acos(...), 1: arg v - acos(...), -1: an end (both)
};

struct RegionBox {
  Eigen::Vector2d direction;     // as given (each > 0)
  Eigen::Vector2d corner_s;      // t* d: the per-actuator delays of the largest box
  double omega_rad_s = 0.0;      // the frequency of the crossing point that stops it
};

struct DelayRegion {
  DelayModel method;
  double lambda = 4.0;
  std::vector<int> interface_stories;     // 1-based story of each actuator
  std::vector<CriticalDelayResult> alone; // per actuator j: tau_cr with the other undelayed
  CriticalDelayResult equal;              // both delays equal (critical-delay's tau_cr)
  double tau_max_s = 0.0;
  std::vector<RegionPoint> boundary;      // one per ray with a crossing within tau_max, ascending alpha
  int open_rays = 0;                      // rays without a crossing within tau_max
  std::vector<CrossingCurve> curves;
  std::vector<RegionBox> boxes;
};

// The first crossing point on the ray tau = rho (cos alpha, sin alpha), 0 < rho <= rho_max.
std::optional<RegionPoint> first_crossing_on_ray(const LoopModel& L, const std::vector<CrossingCurve>& curves,
                                                 double alpha_rad, double rho_max_s);

// The crossing curves of a loop with two interfaces: the crossing set found on `frequencies`
// log-spaced points over the loop's band (continuous: 1e-3 to 30 x its undelayed poles' range;
// discrete: to pi/dt), its ends by bisection, then points inserted until no segment turns a
// phase by more than 0.02 rad or moves a delay by more than tau_resolution_s.
std::vector<CrossingCurve> crossing_curves(const LoopModel& L, int frequencies, double tau_resolution_s);

// The largest box along `direction` (both > 0): nothing when the crossing set is empty.
std::optional<RegionBox> largest_box(const LoopModel& L, const std::vector<CrossingCurve>& curves,
                                     const Eigen::Vector2d& direction);

// More than two actuators: no curve to trace, but the largest box [0, t d] of delays along d
// (each d_j > 0), by the same rule as largest_box(). det(I + H G) is affine in h1 and in h2 once
// the other actuators' phases are fixed: A + B h1 + C h2 + D h1 h2, so (theta1, theta2) follow
// from them as for two actuators (a = B/A, b = C/A, c = D/A). The phases of actuators 3..r are
// sampled, `phase_steps` per 2 pi each, on the log grid of `frequencies` points, and the smallest
// max_j theta_j / (w d_j) is then refined on finer grids around it. It is a sampled minimum: a
// crossing point between samples can stop the box up to one phase step earlier (the margin
// covers it; docs/cli.md). Precondition: L.interfaces() >= 2 and d.size() == L.interfaces().
struct BoxAlong {
  Eigen::VectorXd direction, corner_s;
  double omega_rad_s = 0.0;
};
std::optional<BoxAlong> largest_box_along(const LoopModel& L, const Eigen::VectorXd& direction, int frequencies, int phase_steps);

struct ActuatorBoxes {
  DelayModel method;
  std::vector<int> interface_stories;      // 1-based
  std::vector<CriticalDelayResult> alone;  // per actuator: tau_cr with every other undelayed
  CriticalDelayResult equal;               // all delays equal
  int phase_steps = 0;
  std::vector<BoxAlong> boxes;
};
// The boxes of a frame with three or more actuators (and the single-actuator and equal-delay
// tau_cr beside them). Throws std::invalid_argument as delay_region() for the method, the frame
// unstable without delay, fewer than three actuators, or a direction of the wrong size or sign.
ActuatorBoxes actuator_boxes(const FrameModel& model, const DelayModel& method, double lambda,
                             const std::vector<Eigen::VectorXd>& directions);
nlohmann::json boxes_document(const FrameModel& model, const ActuatorBoxes& b);
std::string boxes_table(const FrameModel& model, const ActuatorBoxes& b);

// The region of `model` for one exact method (continuous-exact or discrete-exact). Throws
// std::invalid_argument for a frame without exactly two interface stories, a Pade method, a
// frame unstable without delay, or a bad direction.
DelayRegion delay_region(const FrameModel& model, const DelayModel& method, double lambda,
                         const std::vector<Eigen::Vector2d>& directions, const RegionOptions& opt = {});

nlohmann::json region_document(const FrameModel& model, const DelayRegion& r);
std::string region_table(const FrameModel& model, const DelayRegion& r);
// region_boundary.csv (tau1_s,tau2_s), region_curves.csv, region.json and the plot's script.
OutputFiles region_outputs(const FrameModel& model, const DelayRegion& r);
std::vector<std::string> region_plot_scripts();

}  // namespace rths::analysis
