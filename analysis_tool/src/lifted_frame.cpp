#include "lifted_frame.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "frame_matrices.hpp"
#include "rths/model/partition.hpp"

namespace rths::analysis {
namespace {

using Eigen::MatrixXd;
using model::Substructure;

[[noreturn]] void bad(const std::string& what) { throw std::invalid_argument(what); }

}  // namespace

LiftedFrame build_lifted_frame(const std::vector<model::Story>& stories, double step, double lambda) {
  const int count = static_cast<int>(stories.size());
  if (count == 0) bad("stories: the frame has no story");
  auto st = [&](int i) -> const model::Story& { return stories[static_cast<std::size_t>(i)]; };
  for (int i = 0; i < count; ++i)
    if (!(st(i).mass_kg > 0.0) || !std::isfinite(st(i).mass_kg) || !(st(i).stiffness_N_per_m >= 0.0) ||
        !std::isfinite(st(i).stiffness_N_per_m) || !(st(i).damping_Ns_per_m >= 0.0) || !std::isfinite(st(i).damping_Ns_per_m))
      bad("stories: story " + std::to_string(i + 1) + " needs a positive mass and finite, non-negative k and c");
  require_runnable(stories);

  // Floor j (1-based, 0 = ground) among the numerical floors, or -1 (build_substructure).
  std::vector<int> index(static_cast<std::size_t>(count) + 1, -1);
  int n = 0;
  for (int j = 1; j <= count; ++j) index[static_cast<std::size_t>(j)] = st(j - 1).mass_from == Substructure::numerical ? n++ : -1;
  auto idx = [&](int j) { return index[static_cast<std::size_t>(j)]; };

  LiftedFrame fr;
  NumericalPart& num = fr.num;
  MatrixXd mass = MatrixXd::Zero(n, n), damping = MatrixXd::Zero(n, n), stiffness = MatrixXd::Zero(n, n);
  MatrixXd a_damping = MatrixXd::Zero(n, n), a_stiffness = MatrixXd::Zero(n, n);
  std::vector<Eigen::VectorXd> u_cols, row_list;
  for (int i = 0; i < count; ++i) {
    const model::Story& s = st(i);
    const int bottom = idx(i), top = idx(i + 1);
    if (top >= 0) mass(top, top) = s.mass_kg;
    auto add = [&](MatrixXd& m, double value) {
      if (top >= 0) m(top, top) += value;
      if (bottom >= 0) m(bottom, bottom) += value;
      if (top >= 0 && bottom >= 0) {
        m(top, bottom) -= value;
        m(bottom, top) -= value;
      }
    };
    if (s.force_from == Substructure::numerical) {  // on numerical floors (require_runnable)
      add(stiffness, s.stiffness_N_per_m);
      add(damping, s.damping_Ns_per_m);
      add(a_stiffness, s.stiffness_N_per_m);
      add(a_damping, s.damping_Ns_per_m);
      continue;
    }
    if (bottom < 0 && top < 0) continue;  // inside the specimen
    add(a_stiffness, s.stiffness_N_per_m);
    add(a_damping, s.damping_Ns_per_m);
    Eigen::VectorXd u = Eigen::VectorXd::Zero(n), row = Eigen::VectorXd::Zero(n);
    if (top >= 0) u(top) = 1.0;
    if (bottom >= 0) u(bottom) = -1.0;
    if (top >= 0 && bottom >= 0) {
      row(top) = 1.0;
      row(bottom) = -1.0;
    } else {
      row(top >= 0 ? top : bottom) = 1.0;
    }
    u_cols.push_back(u);
    row_list.push_back(row);
  }
  const int r = static_cast<int>(u_cols.size());
  num.n = n;
  num.r = r;
  num.step = step;
  MatrixXd U(n, r);
  num.rows.resize(r, n);
  for (int j = 0; j < r; ++j) {
    U.col(j) = u_cols[static_cast<std::size_t>(j)];
    num.rows.row(j) = row_list[static_cast<std::size_t>(j)].transpose();
  }
  const MatrixXd X = 2.0 * lambda * mass + lambda * step * a_damping + 2.0 * step * step * a_stiffness;
  Eigen::PartialPivLU<MatrixXd> x_lu(X);
  if (!(x_lu.rcond() > 1e-13)) bad("stories: the Gui-lambda matrix 2 lambda M + lambda dt C + 2 dt^2 K is singular");
  const MatrixXd alpha = x_lu.solve(2.0 * lambda * mass);
  const Eigen::VectorXd minv = mass.diagonal().cwiseInverse();  // lumped masses: M is diagonal
  num.dt_alpha = step * alpha;
  num.dt2_alpha = step * step * alpha;
  num.minv_c = minv.asDiagonal() * damping;
  num.minv_k = minv.asDiagonal() * stiffness;
  num.minv_u = minv.asDiagonal() * U;

  // The specimen (host_sim/src/specimen.cpp): every floor's displacement X = Px x + Pu u (index 0
  // is the ground), the physical floors from the state, an interface's numerical end from its
  // actuator (a column between numerical floors: its drift, put on the top floor).
  PhysicalPart& ph = fr.phys;
  std::vector<int> physical;  // 1-based floors
  for (int j = 1; j <= count; ++j)
    if (st(j - 1).mass_from == Substructure::physical) physical.push_back(j);
  const int np = static_cast<int>(physical.size());
  ph.np = np;
  ph.r = r;
  MatrixXd Px = MatrixXd::Zero(count + 1, np), Pu = MatrixXd::Zero(count + 1, r);
  for (int p = 0; p < np; ++p) Px(physical[static_cast<std::size_t>(p)], p) = 1.0;
  std::vector<int> interface_story;
  for (int i = 0; i < count; ++i)
    if (model::interface_story(stories.data(), stories.size(), static_cast<std::size_t>(i))) interface_story.push_back(i);
  for (int j = 0; j < r; ++j) {
    const int i = interface_story[static_cast<std::size_t>(j)];
    const bool top_num = st(i).mass_from == Substructure::numerical;
    const int floor = top_num ? i + 1 : i;
    Pu.row(floor).setZero();  // the last interface on a floor sets it (as Specimen::assemble)
    Pu(floor, j) = 1.0;
  }
  // Story i's force k (X(i+1) - X(i)) + c (V(i+1) - V(i)), as rows over x, u (k) and v, du (c).
  auto story_rows = [&](int i, Eigen::RowVectorXd& kx, Eigen::RowVectorXd& ku, Eigen::RowVectorXd& cx,
                        Eigen::RowVectorXd& cu) {
    const double k = st(i).stiffness_N_per_m, c = st(i).damping_Ns_per_m;
    // Without physical floors Px has no columns and no storage: a row of it would offset a null
    // pointer (undefined behaviour, which UBSan reports), so its rows are made empty instead.
    const Eigen::RowVectorXd dx = np > 0 ? Eigen::RowVectorXd(Px.row(i + 1) - Px.row(i)) : Eigen::RowVectorXd(0);
    kx = k * dx;
    ku = k * (Pu.row(i + 1) - Pu.row(i));
    cx = c * dx;
    cu = c * (Pu.row(i + 1) - Pu.row(i));
  };
  ph.A = MatrixXd::Zero(2 * np, 2 * np);
  ph.Bu = MatrixXd::Zero(2 * np, r);
  ph.Bd = MatrixXd::Zero(2 * np, r);
  ph.A.topRightCorner(np, np).setIdentity();
  Eigen::RowVectorXd kx, ku, cx, cu;
  for (int p = 0; p < np; ++p) {
    const int floor = physical[static_cast<std::size_t>(p)];
    const double m = st(floor - 1).mass_kg;
    for (int i : {floor - 1, floor}) {
      if (i >= count) continue;
      const double sign = i == floor - 1 ? 1.0 : -1.0;  // the story below pushes, the one above pulls
      story_rows(i, kx, ku, cx, cu);
      ph.A.block(np + p, 0, 1, np) -= sign / m * kx;
      ph.A.block(np + p, np, 1, np) -= sign / m * cx;
      ph.Bu.row(np + p) -= sign / m * ku;
      ph.Bd.row(np + p) -= sign / m * cu;
    }
  }
  ph.Fz = MatrixXd::Zero(r, 2 * np);
  ph.Fu = MatrixXd::Zero(r, r);
  ph.Fd = MatrixXd::Zero(r, r);
  for (int j = 0; j < r; ++j) {
    story_rows(interface_story[static_cast<std::size_t>(j)], kx, ku, cx, cu);
    if (np > 0) {  // (as above)
      ph.Fz.block(j, 0, 1, np) = kx;
      ph.Fz.block(j, np, 1, np) = cx;
    }
    ph.Fu.row(j) = ku;
    ph.Fd.row(j) = cu;
  }
  return fr;
}

}  // namespace rths::analysis
