#include "rig_emulator.hpp"

#include <cmath>
#include <memory>

#include "rths/fixed/q_format_eigen.hpp"

namespace rths::sim {
namespace {

using model::Substructure;

// The physical floors, moved by the actuators at the numerical ends of the interface stories.
class Specimen {
 public:
  explicit Specimen(const std::vector<model::Story>& s) : stories_(s) {
    const int n = static_cast<int>(s.size());
    for (int j = 1; j <= n; ++j)
      if (s[static_cast<std::size_t>(j - 1)].floor == Substructure::physical) physical_.push_back(j);
    for (int i = 0; i < n; ++i) {
      const model::Story& st = s[static_cast<std::size_t>(i)];
      const bool bottom_num = i > 0 && s[static_cast<std::size_t>(i - 1)].floor == Substructure::numerical;
      const bool top_num = st.floor == Substructure::numerical;
      if (st.story == Substructure::physical && (bottom_num || top_num)) interface_.push_back({i, bottom_num, top_num});
    }
    x_ = v_ = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(physical_.size()));
  }

  int physical_floors() const { return static_cast<int>(physical_.size()); }
  const Eigen::VectorXd& displacement() const { return x_; }

  // Restoring force of each interface story for actuator positions u and rates du.
  Eigen::VectorXd forces(const Eigen::VectorXd& u, const Eigen::VectorXd& du) const {
    Eigen::VectorXd X, V;
    assemble(x_, v_, u, du, X, V);
    Eigen::VectorXd f(static_cast<Eigen::Index>(interface_.size()));
    for (std::size_t j = 0; j < interface_.size(); ++j) f(static_cast<Eigen::Index>(j)) = story_force(interface_[j].story, X, V);
    return f;
  }

  // RK4 over [t, t + h]; act(t, u, du) gives the actuators' positions and rates.
  void step(double t, double h, const std::function<void(double, Eigen::VectorXd&, Eigen::VectorXd&)>& act,
            const std::function<double(double)>& ag) {
    auto deriv = [&](double tt, const Eigen::VectorXd& x, const Eigen::VectorXd& v, Eigen::VectorXd& dx, Eigen::VectorXd& dv) {
      Eigen::VectorXd u, du, X, V;
      act(tt, u, du);
      assemble(x, v, u, du, X, V);
      dx = v;
      dv.resize(v.size());
      for (std::size_t p = 0; p < physical_.size(); ++p) {
        const int floor = physical_[p];
        // The stories below and above this floor (physical stories only touch it: validated).
        double force = story_force(floor - 1, X, V);                                 // pulls up when it drifts
        if (floor < static_cast<int>(stories_.size())) force -= story_force(floor, X, V);  // the one above pulls down
        dv(static_cast<Eigen::Index>(p)) = -force / stories_[static_cast<std::size_t>(floor - 1)].mass_kg - ag(tt);
      }
    };
    Eigen::VectorXd k1x, k1v, k2x, k2v, k3x, k3v, k4x, k4v;
    deriv(t, x_, v_, k1x, k1v);
    deriv(t + h / 2, x_ + h / 2 * k1x, v_ + h / 2 * k1v, k2x, k2v);
    deriv(t + h / 2, x_ + h / 2 * k2x, v_ + h / 2 * k2v, k3x, k3v);
    deriv(t + h, x_ + h * k3x, v_ + h * k3v, k4x, k4v);
    x_ += h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x);
    v_ += h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
  }

 private:
  struct Interface {
    int story;
    bool bottom_numerical, top_numerical;
  };

  // Story i's force k drift + c drift-rate (floor 0 is the ground).
  double story_force(int i, const Eigen::VectorXd& X, const Eigen::VectorXd& V) const {
    const model::Story& s = stories_[static_cast<std::size_t>(i)];
    const double drift = X(i + 1) - X(i), rate = V(i + 1) - V(i);
    return s.stiffness_N_per_m * drift + s.damping_Ns_per_m * rate;
  }

  // Every floor's displacement (index 0 = ground): physical floors from the state, numerical
  // ends of interface stories from the actuators (a column's drift put on its top floor).
  void assemble(const Eigen::VectorXd& x, const Eigen::VectorXd& v, const Eigen::VectorXd& u, const Eigen::VectorXd& du,
                Eigen::VectorXd& X, Eigen::VectorXd& V) const {
    const Eigen::Index n = static_cast<Eigen::Index>(stories_.size()) + 1;
    X = V = Eigen::VectorXd::Zero(n);
    for (std::size_t p = 0; p < physical_.size(); ++p) X(physical_[p]) = x(static_cast<Eigen::Index>(p)), V(physical_[p]) = v(static_cast<Eigen::Index>(p));
    for (std::size_t j = 0; j < interface_.size(); ++j) {
      const Interface& in = interface_[j];
      const Eigen::Index floor = in.top_numerical ? in.story + 1 : in.story;
      X(floor) = u(static_cast<Eigen::Index>(j));
      V(floor) = du(static_cast<Eigen::Index>(j));
    }
  }

  std::vector<model::Story> stories_;
  std::vector<int> physical_;
  std::vector<Interface> interface_;
  Eigen::VectorXd x_, v_;
};

// The actuator: follows the command trajectory (each command reached at the next tick) tau late,
// optionally through a first-order lag.
class Actuator {
 public:
  Actuator(int count, double dt, double delay, double time_constant)
      : n_(count), dt_(dt), delay_(delay), tc_(time_constant), y_(Eigen::VectorXd::Zero(count)) {
    points_.push_back(Eigen::VectorXd::Zero(count));  // r(0) = 0: at rest
  }
  // The command issued at tick k, to be reached at t_{k+1}.
  void command(const Eigen::VectorXd& c) { points_.push_back(c); }
  // The delayed reference and its slope at t.
  void reference(double t, Eigen::VectorXd& r, Eigen::VectorXd& dr) const {
    const double s = (t - delay_) / dt_;
    if (s <= 0.0) {
      r = points_.front(), dr = Eigen::VectorXd::Zero(n_);
      return;
    }
    const std::size_t i = static_cast<std::size_t>(std::floor(s));
    if (i + 1 >= points_.size()) {
      r = points_.back(), dr = Eigen::VectorXd::Zero(n_);
      return;
    }
    const double f = s - static_cast<double>(i);
    dr = (points_[i + 1] - points_[i]) / dt_;
    r = points_[i] + f * (points_[i + 1] - points_[i]);
  }
  bool lagged() const { return tc_ > 0.0; }
  double time_constant() const { return tc_; }
  Eigen::VectorXd& lag_state() { return y_; }

 private:
  int n_;
  double dt_, delay_, tc_;
  std::vector<Eigen::VectorXd> points_;
  Eigen::VectorXd y_;
};

template <int N, int R, typename Scalar>
RigRun run(const std::vector<model::Story>& stories, const RigOptions& opt) {
  RigRun out;
  out.dt_s = opt.dt_s;
  out.numerical_floors = N;
  out.actuators = R;
  auto ctl = std::make_unique<control::Controller<N, R, Scalar>>();
  const auto cs = ctl->configure(stories.data(), stories.size(), opt.dt_s, opt.lambda, opt.controller);
  if (cs != control::ConfigureStatus::ok) {
    out.error = std::string("controller configuration failed: ") +
                (cs == control::ConfigureStatus::bad_model ? control::describe(ctl->build_result())
                 : cs == control::ConfigureStatus::bad_substructure ? control::describe(ctl->configure_result())
                                                                     : "bad controller settings");
    return out;
  }
  const control::ArmStatus as = ctl->arm(opt.limit);
  if (as != control::ArmStatus::ok) {
    out.error = std::string("refused to arm: ") + control::describe(as) +
                (as == control::ArmStatus::artifact_rejected ? std::string(": ") + limit::describe(ctl->last_arm_check()) : "");
    return out;
  }
  ctl->start();
  Specimen specimen(stories);
  out.physical_floors = specimen.physical_floors();
  Actuator act(R, opt.dt_s, opt.actuator_delay_s, opt.actuator_time_constant_s);
  const double tau = opt.actuator_delay_s;
  auto ground_on_table = [&](double t) { return t - tau < 0.0 ? 0.0 : opt.ground(t - tau); };
  auto positions = [&](double t, Eigen::VectorXd& u, Eigen::VectorXd& du) {
    if (!act.lagged()) return act.reference(t, u, du);
    Eigen::VectorXd r, dr;
    act.reference(t, r, dr);
    u = act.lag_state();
    du = (r - u) / act.time_constant();
  };

  const long ticks = std::lround(opt.duration_s / opt.dt_s) + std::lround((opt.controller.ramp_time_s + 0.05) / opt.dt_s);
  const long finish_tick = std::lround(opt.duration_s / opt.dt_s);
  for (long k = 0; k <= ticks; ++k) {
    const double t = static_cast<double>(k) * opt.dt_s;
    Eigen::VectorXd u, du;
    positions(t, u, du);
    const Eigen::VectorXd f = specimen.forces(u, du);
    control::TickInput<R> in;
    for (int j = 0; j < R; ++j) in.measured_displacement_m(j) = u(j), in.measured_force_N(j) = f(j);
    in.ground_accel_mps2 = opt.ground(t);
    if (k == finish_tick) ctl->finish();
    const control::TickOutput<R> o = ctl->tick(in);

    out.time_s.push_back(t);
    out.ground_accel_mps2.push_back(in.ground_accel_mps2);
    Eigen::VectorXd num(N);
    for (int i = 0; i < N; ++i) num(i) = control::as_double(ctl->substructure().displacement()(i));
    out.numerical_m.push_back(num);
    out.physical_m.push_back(specimen.displacement());
    out.target_m.push_back(ctl->last_target());
    out.command_m.push_back(o.command_m);
    out.measured_m.push_back(u);
    out.force_N.push_back(f);
    out.residual_delay_s.push_back(ctl->residual_delay_s());

    act.command(o.command_m);
    const double h = opt.dt_s / opt.substeps;
    for (int s = 0; s < opt.substeps; ++s) {
      const double ts = t + s * h;
      if (act.lagged()) {  // the lag state advances with the specimen (explicit midpoint)
        Eigen::VectorXd r, dr;
        act.reference(ts + h / 2, r, dr);
        act.lag_state() += h * (r - act.lag_state()) / act.time_constant();
      }
      specimen.step(ts, h, positions, ground_on_table);
    }
  }
  out.final_state = ctl->state();
  out.trip_reason = ctl->trip_reason();
  if (ctl->state() == control::State::tripped) out.trip_time_s = ctl->trip_time_s();
  return out;
}

template <int N, int R>
RigRun run_scalar(const std::vector<model::Story>& stories, const RigOptions& opt) {
  switch (opt.scalar) {
    case ControllerScalar::float32: return run<N, R, float>(stories, opt);
    case ControllerScalar::fixed_q31_32: return run<N, R, fixed::Q31_32>(stories, opt);
    case ControllerScalar::float64: break;
  }
  return run<N, R, double>(stories, opt);
}

}  // namespace

RigRun run_rig_mode(const std::vector<model::Story>& stories, const RigOptions& opt) {
  int n = 0, r = 0;
  for (std::size_t i = 0; i < stories.size(); ++i) {
    if (stories[i].floor == Substructure::numerical) ++n;
    const bool below = i > 0 && stories[i - 1].floor == Substructure::numerical;
    if (stories[i].story == Substructure::physical && (below || stories[i].floor == Substructure::numerical)) ++r;
  }
  // The controller is a template on the numerical DOFs and actuators, as on the rig; the host
  // instantiates the sizes a lab is likely to run.
  if (r == 1) {
    switch (n) {
      case 1: return run_scalar<1, 1>(stories, opt);
      case 2: return run_scalar<2, 1>(stories, opt);
      case 3: return run_scalar<3, 1>(stories, opt);
      case 4: return run_scalar<4, 1>(stories, opt);
      case 5: return run_scalar<5, 1>(stories, opt);
      default: break;
    }
  } else if (r == 2) {
    switch (n) {
      case 2: return run_scalar<2, 2>(stories, opt);
      case 3: return run_scalar<3, 2>(stories, opt);
      default: break;
    }
  }
  RigRun out;
  out.error = "rig mode is built for 1-5 numerical floors with one actuator, or 2-3 with two (this model: " +
              std::to_string(n) + " numerical floors, " + std::to_string(r) + " actuators)";
  return out;
}

}  // namespace rths::sim
