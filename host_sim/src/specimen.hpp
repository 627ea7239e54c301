#pragma once
// The physical substructure: the physical floors of a shear frame, moved by the actuators at the
// numerical ends of the interface stories, integrated with RK4. Used by the offline rig-mode
// emulation and by rths-actuator, so both carry the same specimen.

#include <Eigen/Dense>
#include <functional>
#include <vector>

#include "rths/model/story.hpp"

namespace rths::sim {

class Specimen {
 public:
  // act(t, u, du): the actuators' positions u and rates du at time t (one entry per interface story).
  using ActuatorPositions = std::function<void(double, Eigen::VectorXd&, Eigen::VectorXd&)>;
  using GroundAccel = std::function<double(double)>;  // [m/s^2] as the specimen feels it

  // Precondition: a frame a rig can run (model::check_partition, rths/model/partition.hpp).
  explicit Specimen(const std::vector<model::Story>& stories);

  int physical_floors() const { return static_cast<int>(physical_.size()); }
  int interface_stories() const { return static_cast<int>(interface_.size()); }
  const Eigen::VectorXd& displacement() const { return x_; }  // physical floors, absolute to the ground
  const Eigen::VectorXd& velocity() const { return v_; }

  // Restoring force of each interface story for actuator positions u and rates du.
  Eigen::VectorXd forces(const Eigen::VectorXd& u, const Eigen::VectorXd& du) const;

  // One RK4 step over [t, t + h]. Allocates only on the first call (the scratch vectors below).
  void step(double t, double h, const ActuatorPositions& act, const GroundAccel& ag);

  // Back to rest (an actuator node restart keeps the specimen where it is: this is for new runs).
  void reset();

 private:
  struct Interface {
    int story;
    bool bottom_numerical, top_numerical;
  };
  double story_force(int i, const Eigen::VectorXd& X, const Eigen::VectorXd& V) const;
  // Every floor's displacement and velocity into X_, V_ (the actuators' u, du at the interfaces).
  void assemble(const Eigen::VectorXd& x, const Eigen::VectorXd& v, const Eigen::VectorXd& u,
                const Eigen::VectorXd& du) const;
  // The state's derivative at time t: dx = v, dv from the story forces and the ground.
  void derivative(double t, const Eigen::VectorXd& x, const Eigen::VectorXd& v, const ActuatorPositions& act,
                  const GroundAccel& ag, Eigen::VectorXd& dx, Eigen::VectorXd& dv) const;

  std::vector<model::Story> stories_;
  std::vector<int> physical_;
  std::vector<Interface> interface_;
  Eigen::VectorXd x_, v_;
  // Scratch, sized on first use and reused, so that a step does not allocate (the emulations take
  // millions of them). Not state: a Specimen is used from one thread.
  mutable Eigen::VectorXd u_, du_, X_, V_;
  struct Stages {
    Eigen::VectorXd x, v, k1x, k1v, k2x, k2v, k3x, k3v, k4x, k4v;
  } stages_;
};

}  // namespace rths::sim
