#pragma once
// A partitioned frame as the lifted (sampled-data) loop models see it: the numerical substructure
// exactly as the firmware builds and integrates it (substructure_from_model.hpp, substructure.hpp),
// and the physical floors as host_sim's Specimen moves them, in continuous time. Shared by the
// multi-rate analysis and the rig-loop analysis (lifted_loop.hpp). Dynamic sizes.

#include <Eigen/Dense>
#include <vector>

#include "rths/model/story.hpp"

namespace rths::analysis {

// The numerical floors: Gui-lambda at Delta t (step), correct() with the measured forces f:
//   a = -(M^-1 C d' + M^-1 K d + M^-1 U f),  d+ = d + dt v + dt^2 alpha a,  v+ = v + dt alpha a,
// and the interface targets rows d+.
struct NumericalPart {
  int n = 0, r = 0;
  Eigen::MatrixXd minv_c, minv_k, minv_u;  // M^-1 C, M^-1 K (numerical stories), M^-1 U
  Eigen::MatrixXd dt_alpha, dt2_alpha;     // Delta t alpha, Delta t^2 alpha
  Eigen::MatrixXd rows;                    // command_rows (r x n)
  double step = 0.0;                       // Delta t
};

// The physical floors: z = [x; v] of the physical floors, driven by the actuators' positions u
// and rates du (one per interface story),
//   z' = A z + Bu u + Bd du,   f = Fz z + Fu u + Fd du   (f: the interface stories' forces).
struct PhysicalPart {
  int np = 0, r = 0;
  Eigen::MatrixXd A, Bu, Bd, Fz, Fu, Fd;
};

struct LiftedFrame {
  NumericalPart num;
  PhysicalPart phys;
};

// Throws std::invalid_argument ("stories: ...") for a story without positive mass or with a
// negative or non-finite k or c, and for a partition no rig can run (require_runnable).
// Cost: O(stories x floors).
LiftedFrame build_lifted_frame(const std::vector<model::Story>& stories, double step, double lambda);

}  // namespace rths::analysis
