#include "specimen.hpp"

#include "rths/model/partition.hpp"

namespace rths::sim {

using model::Substructure;

Specimen::Specimen(const std::vector<model::Story>& s) : stories_(s) {
  const int n = static_cast<int>(s.size());
  for (int j = 1; j <= n; ++j)
    if (s[static_cast<std::size_t>(j - 1)].mass_from == Substructure::physical) physical_.push_back(j);
  for (int i = 0; i < n; ++i) {
    const auto at = static_cast<std::size_t>(i);
    if (model::interface_story(s.data(), s.size(), at))
      interface_.push_back({i, model::numerical_floor(s.data(), s.size(), at), model::numerical_floor(s.data(), s.size(), at + 1)});
  }
  reset();
}

void Specimen::reset() { x_ = v_ = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(physical_.size())); }

Eigen::VectorXd Specimen::forces(const Eigen::VectorXd& u, const Eigen::VectorXd& du) const {
  assemble(x_, v_, u, du);
  Eigen::VectorXd f(static_cast<Eigen::Index>(interface_.size()));
  for (std::size_t j = 0; j < interface_.size(); ++j) f(static_cast<Eigen::Index>(j)) = story_force(interface_[j].story, X_, V_);
  return f;
}

void Specimen::derivative(double t, const Eigen::VectorXd& x, const Eigen::VectorXd& v, const ActuatorPositions& act,
                          const GroundAccel& ag, Eigen::VectorXd& dx, Eigen::VectorXd& dv) const {
  act(t, u_, du_);
  assemble(x, v, u_, du_);
  dx = v;
  dv.resize(v.size());
  for (std::size_t p = 0; p < physical_.size(); ++p) {
    const int floor = physical_[p];
    // The stories below and above this floor (physical stories only touch it: validated).
    double force = story_force(floor - 1, X_, V_);                                       // pulls up when it drifts
    if (floor < static_cast<int>(stories_.size())) force -= story_force(floor, X_, V_);  // the one above pulls down
    dv(static_cast<Eigen::Index>(p)) = -force / stories_[static_cast<std::size_t>(floor - 1)].mass_kg - ag(t);
  }
}

void Specimen::step(double t, double h, const ActuatorPositions& act, const GroundAccel& ag) {
  Stages& s = stages_;
  derivative(t, x_, v_, act, ag, s.k1x, s.k1v);
  s.x = x_ + h / 2 * s.k1x;
  s.v = v_ + h / 2 * s.k1v;
  derivative(t + h / 2, s.x, s.v, act, ag, s.k2x, s.k2v);
  s.x = x_ + h / 2 * s.k2x;
  s.v = v_ + h / 2 * s.k2v;
  derivative(t + h / 2, s.x, s.v, act, ag, s.k3x, s.k3v);
  s.x = x_ + h * s.k3x;
  s.v = v_ + h * s.k3v;
  derivative(t + h, s.x, s.v, act, ag, s.k4x, s.k4v);
  x_ += h / 6 * (s.k1x + 2 * s.k2x + 2 * s.k3x + s.k4x);
  v_ += h / 6 * (s.k1v + 2 * s.k2v + 2 * s.k3v + s.k4v);
}

// Story i's force k drift + c drift-rate (floor 0 is the ground).
double Specimen::story_force(int i, const Eigen::VectorXd& X, const Eigen::VectorXd& V) const {
  const model::Story& s = stories_[static_cast<std::size_t>(i)];
  const double drift = X(i + 1) - X(i), rate = V(i + 1) - V(i);
  return s.stiffness_N_per_m * drift + s.damping_Ns_per_m * rate;
}

// Every floor's displacement (index 0 = ground): physical floors from the state, numerical ends of
// interface stories from the actuators (a column's drift put on its top floor).
void Specimen::assemble(const Eigen::VectorXd& x, const Eigen::VectorXd& v, const Eigen::VectorXd& u,
                        const Eigen::VectorXd& du) const {
  const Eigen::Index n = static_cast<Eigen::Index>(stories_.size()) + 1;
  X_.setZero(n);
  V_.setZero(n);
  for (std::size_t p = 0; p < physical_.size(); ++p) {
    X_(physical_[p]) = x(static_cast<Eigen::Index>(p));
    V_(physical_[p]) = v(static_cast<Eigen::Index>(p));
  }
  for (std::size_t j = 0; j < interface_.size(); ++j) {
    const Interface& in = interface_[j];
    const Eigen::Index floor = in.top_numerical ? in.story + 1 : in.story;
    X_(floor) = u(static_cast<Eigen::Index>(j));
    V_(floor) = du(static_cast<Eigen::Index>(j));
  }
}

}  // namespace rths::sim
