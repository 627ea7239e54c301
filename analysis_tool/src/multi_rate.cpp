#include "multi_rate.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "frame_matrices.hpp"
#include "rths/control/command_generator.hpp"
#include "rths/model/partition.hpp"

namespace rths::analysis {
namespace {

using Eigen::MatrixXd;
using model::Substructure;

constexpr double kPi = 3.14159265358979323846;

[[noreturn]] void bad(const std::string& what) { throw std::invalid_argument(what); }

// ---------------------------------------------------------------------------------------------
// The numerical substructure exactly as the firmware builds and integrates it
// (substructure_from_model.hpp, substructure.hpp), with dynamic sizes.
struct Numerical {
  int n = 0, r = 0;
  MatrixXd minv_c, minv_k, minv_u;  // M^-1 C, M^-1 K (numerical stories), M^-1 U
  MatrixXd dt_alpha, dt2_alpha;     // Delta t alpha, Delta t^2 alpha
  MatrixXd rows;                    // command_rows (r x n)
  double step = 0.0;                // Delta t
};

// The physical floors as host_sim's Specimen moves them: z = [x; v] of the physical floors,
//   z' = A z + Bu u + Bd du,   f = Fz z + Fu u + Fd du   (f: the interface stories' forces).
struct Physical {
  int np = 0, r = 0;
  MatrixXd A, Bu, Bd, Fz, Fu, Fd;
};

struct Frame {
  Numerical num;
  Physical phys;
};

Frame build_frame(const std::vector<model::Story>& stories, double step, double lambda) {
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

  Frame fr;
  Numerical& num = fr.num;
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
  Physical& ph = fr.phys;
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

// e^A by scaling and squaring with a Taylor series (the matrices are small: 2 np + 2 r).
MatrixXd expm(const MatrixXd& A) {
  const double norm = A.cwiseAbs().colwise().sum().maxCoeff();
  int s = 0;
  if (norm > 0.25) s = static_cast<int>(std::ceil(std::log2(norm / 0.25)));
  const MatrixXd B = A / std::ldexp(1.0, s);
  MatrixXd E = MatrixXd::Identity(A.rows(), A.cols()), term = E;
  for (int k = 1; k <= 30; ++k) {  // ||B|| <= 1/4: 1/4^k / k! < 1e-20 by k = 18
    term = term * B / static_cast<double>(k);
    E += term;
    if (term.cwiseAbs().maxCoeff() < 1e-20 * E.cwiseAbs().maxCoeff()) break;
  }
  for (int i = 0; i < s; ++i) E = E * E;
  return E;
}

// The exact map of the physical floors over h with u linear: u(t) = u0 + t g, du = g.
struct Piece {
  MatrixXd zz, zu, zg;
};

Piece piece(const Physical& ph, double h) {
  const int np2 = 2 * ph.np, r = ph.r;
  MatrixXd aug = MatrixXd::Zero(np2 + 2 * r, np2 + 2 * r);
  aug.topLeftCorner(np2, np2) = ph.A;
  aug.block(0, np2, np2, r) = ph.Bu;
  aug.block(0, np2 + r, np2, r) = ph.Bd;
  aug.block(np2, np2 + r, r, r).setIdentity();  // u' = g
  const MatrixXd E = expm(aug * h);
  return {E.topLeftCorner(np2, np2), E.block(0, np2, np2, r), E.block(0, np2 + r, np2, r)};
}

// Everything one block map at one tau needs.
struct Lifted {
  Frame frame;
  MultiRateLoop loop;
  MatrixXd weights;  // N x 5 (command_generator_weights)
  int history = 0;   // taps of the target history the weights use
  int q = 0;         // tau = (q + phi) dt
  double phi = 0.0;
  Piece first, second;  // [t_n, t_n + phi dt] and [t_n + phi dt, t_{n+1}]

  int taps() const { return q + 2; }
  int states() const {
    const int r = frame.num.r;
    return 2 * frame.num.n + history * r + taps() * r + 2 * frame.phys.np;
  }
};

Lifted prepare(const std::vector<model::Story>& stories, const MultiRateLoop& loop, double tau) {
  validate(loop);
  if (!(tau >= 0.0) || !std::isfinite(tau)) bad("tau_s must be finite and >= 0");
  Lifted L;
  L.loop = loop;
  L.frame = build_frame(stories, loop.substeps * loop.tick_s, loop.lambda);
  L.weights = command_generator_weights(loop);
  for (int i = 0; i < 4; ++i)
    if (L.weights.col(i).cwiseAbs().maxCoeff() > 0.0) L.history = i + 1;
  const double x = tau / loop.tick_s;
  double q = std::floor(x), phi = x - q;
  if (phi < 1e-12) phi = 0.0;                  // on a tick: no first piece
  if (phi > 1.0 - 1e-12) q += 1.0, phi = 0.0;  // (rounding of tau = q dt)
  if (q > 1e6) bad("tau_s is more than a million ticks");
  L.q = static_cast<int>(q);
  L.phi = phi;
  if (L.frame.phys.np > 0) {
    if (phi > 0.0) L.first = piece(L.frame.phys, phi * loop.tick_s);
    L.second = piece(L.frame.phys, (1.0 - phi) * loop.tick_s);
  }
  return L;
}

// One block applied to the columns of S (each a lifted state); the commands of its ticks are
// appended to `commands` when given.
MatrixXd propagate(const Lifted& L, const MatrixXd& S, std::vector<MatrixXd>* commands = nullptr) {
  const Numerical& num = L.frame.num;
  const Physical& ph = L.frame.phys;
  const int n = num.n, r = num.r, np2 = 2 * ph.np, cols = static_cast<int>(S.cols());
  const int N = L.loop.substeps, q = L.q, taps = L.taps();  // L enters through the weights
  const double dt = L.loop.tick_s, phi = L.phi;
  int row = 0;
  const MatrixXd D = S.middleRows(row, n);
  row += n;
  const MatrixXd V = S.middleRows(row, n);
  row += n;
  std::vector<MatrixXd> H, cmd;  // H[i] = d_{b-i} (targets), cmd[i] = c_{n-1-i}
  for (int i = 0; i < L.history; ++i, row += r) H.push_back(S.middleRows(row, r));
  for (int i = 0; i < taps; ++i, row += r) cmd.push_back(S.middleRows(row, r));
  MatrixXd Z = S.middleRows(row, np2);

  MatrixXd Dn, Vn, T;
  std::vector<MatrixXd> cc(static_cast<std::size_t>(taps) + 1);  // cc[m] = c_{n-m} after c_n
  for (int j = 0; j < N; ++j) {
    auto c_ = [&](int i) -> const MatrixXd& { return cmd[static_cast<std::size_t>(i)]; };
    // The measurement at t_n: r(t_n) = P(t_n - tau) and its slope (ServoActuator::reference).
    // Inside a segment (phi > 0) its slope; on a breakpoint (tau = q dt, q >= 1) the slope of the
    // segment after it (upper_bound); at tau = 0 the limit tau -> 0+ (the segment that ends now).
    MatrixXd u, du;
    if (phi > 0.0 || q == 0) {
      u = phi * c_(q + 1) + (1.0 - phi) * c_(q);
      du = (c_(q) - c_(q + 1)) / dt;
    } else {
      u = c_(q);
      du = (c_(q - 1) - c_(q)) / dt;
    }
    if (j == 0) {  // correct() with the forces measured now, predict() the block's target
      MatrixXd f = ph.Fu * u + ph.Fd * du;
      if (np2 > 0) f += ph.Fz * Z;
      const MatrixXd a = -(num.minv_c * V + num.minv_k * D + num.minv_u * f);
      Dn = D + num.step * V + num.dt2_alpha * a;
      Vn = V + num.dt_alpha * a;
      T = num.rows * Dn;
    }
    MatrixXd c = L.weights(j, 4) * T;
    for (int i = 0; i < L.history; ++i) c += L.weights(j, i) * H[static_cast<std::size_t>(i)];
    if (commands != nullptr) commands->push_back(c);
    cc[0] = c;
    for (int m = 1; m <= taps; ++m) cc[static_cast<std::size_t>(m)] = cmd[static_cast<std::size_t>(m - 1)];
    if (np2 > 0) {  // the physical floors over [t_n, t_{n+1}]: u = P(t - tau), linear on each piece
      auto k_ = [&](int m) -> const MatrixXd& { return cc[static_cast<std::size_t>(m)]; };
      if (phi > 0.0) Z = L.first.zz * Z + L.first.zu * u + L.first.zg * ((k_(q + 1) - k_(q + 2)) / dt);
      Z = L.second.zz * Z + L.second.zu * k_(q + 1) + L.second.zg * ((k_(q) - k_(q + 1)) / dt);
    }
    for (int m = 0; m < taps; ++m) cmd[static_cast<std::size_t>(m)] = cc[static_cast<std::size_t>(m)];
  }
  MatrixXd out(S.rows(), cols);
  row = 0;
  out.middleRows(row, n) = Dn;
  row += n;
  out.middleRows(row, n) = Vn;
  row += n;
  for (int i = 0; i < L.history; ++i, row += r) out.middleRows(row, r) = i == 0 ? T : H[static_cast<std::size_t>(i - 1)];
  for (int i = 0; i < taps; ++i, row += r) out.middleRows(row, r) = cmd[static_cast<std::size_t>(i)];
  out.middleRows(row, np2) = Z;
  return out;
}

MatrixXd block_map(const Lifted& L) {
  const int s = L.states();
  return propagate(L, MatrixXd::Identity(s, s));
}

// Diagonal similarity by powers of 2 that evens out row and column norms (Parlett-Reinsch), so
// that the eigenvalues of a map mixing metres, m/s and 1/dt-scaled differences are accurate.
// A <- D^-1 A D; returns D.
Eigen::VectorXd balance(MatrixXd& A) {
  const Eigen::Index n = A.rows();
  Eigen::VectorXd d = Eigen::VectorXd::Ones(n);
  bool changed = true;
  for (int sweep = 0; changed && sweep < 100; ++sweep) {
    changed = false;
    for (Eigen::Index i = 0; i < n; ++i) {
      const double c = A.col(i).cwiseAbs().sum() - std::abs(A(i, i));
      const double r = A.row(i).cwiseAbs().sum() - std::abs(A(i, i));
      if (!(c > 0.0) || !(r > 0.0)) continue;
      double f = 1.0, cc = c;
      const double s = c + r;
      while (cc < r / 2.0) cc *= 2.0, f *= 2.0;
      while (cc >= r * 2.0) cc /= 2.0, f /= 2.0;
      if ((cc + r / f) < 0.95 * s) {
        changed = true;
        d(i) *= f;
        A.row(i) /= f;
        A.col(i) *= f;
      }
    }
  }
  return d;
}

double spectral_radius_of(MatrixXd phi) {
  balance(phi);
  Eigen::EigenSolver<MatrixXd> es(phi, false);
  if (es.info() != Eigen::Success) throw std::runtime_error("multi-rate lifted map: eigenvalues did not converge");
  return es.eigenvalues().cwiseAbs().maxCoeff();
}

// The dominant eigenvalue and its frequency, the alias resolved from the eigen-solution's commands.
void critical_mode(const Lifted& L, MultiRateCriticalDelay& out) {
  MatrixXd phi = block_map(L);
  out.lifted_states = static_cast<int>(phi.rows());
  const Eigen::VectorXd d = balance(phi);
  Eigen::EigenSolver<MatrixXd> es(phi, true);
  if (es.info() != Eigen::Success) throw std::runtime_error("multi-rate lifted map: eigenvalues did not converge");
  Eigen::Index k = 0;
  es.eigenvalues().cwiseAbs().maxCoeff(&k);
  const std::complex<double> mu = es.eigenvalues()(k);
  out.critical_eigenvalue = mu;
  const Eigen::VectorXcd v = d.asDiagonal() * es.eigenvectors().col(k);
  const int N = L.loop.substeps;
  const double step = N * L.loop.tick_s, theta = std::arg(mu);
  int best_m = 0;
  if (N > 1) {
    MatrixXd S(v.size(), 2);
    S.col(0) = v.real();
    S.col(1) = v.imag();
    std::vector<MatrixXd> cmds;
    propagate(L, S, &cmds);
    const std::complex<double> log_mu = std::log(mu);
    double best = -1.0;
    for (int m = 0; m < N; ++m) {
      Eigen::VectorXcd P = Eigen::VectorXcd::Zero(L.frame.num.r);
      for (int j = 0; j < N; ++j) {
        const Eigen::VectorXcd y = cmds[static_cast<std::size_t>(j)].col(0).cast<std::complex<double>>() +
                                   std::complex<double>(0.0, 1.0) * cmds[static_cast<std::size_t>(j)].col(1).cast<std::complex<double>>();
        const std::complex<double> w = std::exp(-log_mu * (static_cast<double>(j) / N) -
                                                std::complex<double>(0.0, 2.0 * kPi * m * j / N));
        P += w * y;
      }
      const double e = P.squaredNorm();
      if (e > best * (1.0 + 1e-12)) best = e, best_m = m;
    }
    if (2 * best_m > N) best_m -= N;
  }
  out.omega_cr_rad_s = std::abs(theta + 2.0 * kPi * best_m) / step;
}

}  // namespace

void validate(const MultiRateLoop& loop) {
  if (loop.substeps < 1) bad("substeps must be >= 1 (got " + std::to_string(loop.substeps) + ")");
  if (loop.command_order < 1 || loop.command_order > control::kMaxCommandOrder)
    bad("command_order must be in 1.." + std::to_string(control::kMaxCommandOrder) + " (got " +
        std::to_string(loop.command_order) + ")");
  if (loop.target_latency_ticks < 0 || loop.target_latency_ticks >= loop.substeps)
    bad("target_latency_ticks must be in 0..substeps-1 = 0.." + std::to_string(loop.substeps - 1) + " (got " +
        std::to_string(loop.target_latency_ticks) + ")");
  if (!(loop.tick_s > 0.0) || !std::isfinite(loop.tick_s)) bad("tick_s must be finite and > 0");
  if (!(loop.lambda > 0.0) || !std::isfinite(loop.lambda)) bad("lambda must be finite and > 0");
}

Eigen::MatrixXd command_generator_weights(const MultiRateLoop& loop) {
  validate(loop);
  const int N = loop.substeps, lat = loop.target_latency_ticks;
  using Gen = control::CommandGenerator<1, double>;
  using V1 = Gen::VecR;
  MatrixXd W(N, 5);
  for (int b = 0; b < 5; ++b) {
    auto value = [&](int i) { return V1::Constant(i == b ? 1.0 : 0.0); };  // 0..3: d_{b-i}, 4: d_{b+1}
    Gen g;
    if (!g.configure(N, loop.command_order)) bad("command_order: refused by CommandGenerator");
    g.reset(value(3));
    for (int i = 2; i >= 0; --i)  // three blocks fill the history d_{b-3} .. d_b
      for (int j = 0; j < N; ++j) {
        if (j == lat) g.set_target(value(i));
        g.next();
      }
    for (int j = 0; j < N; ++j) {
      if (j == lat) g.set_target(value(4));
      W(j, b) = g.next()(0);
    }
  }
  return W;
}

MultiRateMap multi_rate_map(const std::vector<model::Story>& stories, const MultiRateLoop& loop, double tau_s) {
  const Lifted L = prepare(stories, loop, tau_s);
  MultiRateMap m;
  m.phi = block_map(L);
  m.numerical_dofs = L.frame.num.n;
  m.interfaces = L.frame.num.r;
  m.physical_floors = L.frame.phys.np;
  m.history_taps = L.history;
  m.command_taps = L.taps();
  return m;
}

double multi_rate_spectral_radius(const std::vector<model::Story>& stories, const MultiRateLoop& loop, double tau_s) {
  return spectral_radius_of(block_map(prepare(stories, loop, tau_s)));
}

MultiRateCriticalDelay multi_rate_critical_delay(const std::vector<model::Story>& stories, const MultiRateLoop& loop,
                                                 double tau_max_s) {
  validate(loop);
  if (!(tau_max_s > 0.0) || !std::isfinite(tau_max_s)) bad("tau_max_s must be finite and > 0");
  MultiRateCriticalDelay out;
  out.searched_tau_max_s = tau_max_s;
  auto rho = [&](double tau) {
    ++out.evaluations;
    return spectral_radius_of(block_map(prepare(stories, loop, tau)));
  };
  out.rho_at_zero = rho(0.0);
  if (out.rho_at_zero >= 1.0) {
    out.unstable_without_delay = true;
    out.found = true;
    critical_mode(prepare(stories, loop, 0.0), out);
    return out;
  }
  const double h = loop.tick_s / 8.0;
  const long steps = static_cast<long>(std::ceil(tau_max_s / h - 1e-9));
  for (long i = 1; i <= steps; ++i) {
    const double hi_tau = std::min(tau_max_s, static_cast<double>(i) * h);
    if (rho(hi_tau) < 1.0) continue;
    double lo = static_cast<double>(i - 1) * h, hi = hi_tau;
    while (hi - lo > 1e-9) {
      const double mid = 0.5 * (lo + hi);
      (rho(mid) >= 1.0 ? hi : lo) = mid;
    }
    out.found = true;
    out.tau_cr_s = 0.5 * (lo + hi);
    critical_mode(prepare(stories, loop, out.tau_cr_s), out);
    return out;
  }
  return out;
}

}  // namespace rths::analysis
