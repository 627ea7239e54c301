#pragma once
// Multi-rate command generation (the signal generation task of the RAT/SGT split): the
// integration produces a target displacement every N control ticks (integration step
// Delta t = N delta t), and this class turns those targets into one command per control tick
// with a predictor-corrector, so that the actuator sees no step at integration boundaries.
//
// Block b runs from target d_b (known) to target d_{b+1} (being computed). Its ticks j = 1..N
// command the trajectory at integration time s = b + j/N:
//   - prediction, while d_{b+1} is unknown: the Lagrange polynomial of the configured order p
//     through the last p + 1 targets d_{b-p} .. d_b, extrapolated to s;
//   - correction, once set_target(d_{b+1}) was called (after tick j0 of the block, s0 = b + j0/N,
//     last command c0): the Lagrange polynomial through (s0, c0), (b + 1, d_{b+1}) and the p - 1
//     targets d_b, d_{b-1}, ..., interpolated at s. The command is continuous where prediction
//     switches to correction and reaches d_{b+1} exactly at the block's end. A target known
//     before the block's first tick (j0 = 0) is interpolated through the targets alone.
// After tick N the block ends and the next one predicts from d_{b+1}. With N = 1 every command
// is its target (the single-rate loop).
//
// A target that is not there when its block ends (the integration overran): the block ends on its
// prediction, late_blocks() counts it, and the target, when it comes, replaces that prediction in
// the history. The owner decides what an overrun means (the controller trips deadline_overrun).
//
// Lifecycle: configure() (may be refused: false, nothing changed), reset(position) before each
// run, then per control tick next(), and once per block set_target(). Not thread-safe: on a
// microcontroller the integration (low priority) hands its target to the tick (high priority)
// through the owner. No heap. Cost per next(): O(p^2 + p R) flops; set_target: O(R).

#include <Eigen/Core>
#include <array>
#include <cstdint>

namespace rths::control {

inline constexpr int kMaxCommandOrder = 3;

// Lagrange interpolation/extrapolation through `count` (1..4) nodes s[i] with values v[i], at s.
// Preconditions: the nodes are distinct. Cost: O(count^2) scalar + O(count R) vector operations.
template <typename Vec>
Vec lagrange_at(const double* nodes, const Vec* values, int count, double s) {
  Vec out = Vec::Zero();
  for (int i = 0; i < count; ++i) {
    double w = 1.0;
    for (int m = 0; m < count; ++m)
      if (m != i) w *= (s - nodes[m]) / (nodes[i] - nodes[m]);
    out += values[i] * typename Vec::Scalar(w);
  }
  return out;
}

template <int R, typename Scalar = double>
class CommandGenerator {
 public:
  using VecR = Eigen::Matrix<Scalar, R, 1>;

  // substeps N >= 1 control ticks per integration step; order p in 1..3. False, and nothing
  // changes, when either is out of range. Call reset() afterwards.
  bool configure(int substeps, int order) {
    if (substeps < 1 || order < 1 || order > kMaxCommandOrder) return false;
    substeps_ = substeps;
    order_ = order;
    return true;
  }

  // Starts a run at rest at `position`: the history is that one target, block 0 begins.
  void reset(const VecR& position) {
    for (auto& t : targets_) t = position;
    known_ = 1;
    j_ = 0;
    target_known_ = false;
    late_pending_ = false;
    last_ = position;
    late_blocks_ = 0;
  }

  // The target that ends the current block, d_{b+1} (or, after a late block, the target of that
  // block, which replaces its prediction). False, and ignored, when the current block already has
  // its target.
  bool set_target(const VecR& target) {
    if (late_pending_) {
      targets_[0] = target;  // the late block's end, so far its prediction
      late_pending_ = false;
      return true;
    }
    if (target_known_) return false;
    next_target_ = target;
    target_known_ = true;
    switch_s_ = static_cast<double>(j_) / substeps_;
    switch_value_ = last_;
    return true;
  }

  // The command for the next control tick. At the block's last tick it is the block's target
  // (or, when late, its prediction) and the next block begins.
  VecR next() {
    ++j_;
    const double s = static_cast<double>(j_) / substeps_;  // position in the block, (0, 1]
    last_ = target_known_ ? corrected(s) : predicted(s);
    if (j_ == substeps_) end_block();
    return last_;
  }

  int substeps() const { return substeps_; }
  int order() const { return order_; }
  // Ticks done in the current block (0..N-1); 0 at a block boundary.
  int substep() const { return j_; }
  bool target_known() const { return target_known_; }
  std::uint32_t late_blocks() const { return late_blocks_; }
  // The last command returned by next() (the reset position before the first).
  const VecR& last_command() const { return last_; }

 private:
  // Targets d_b, d_{b-1}, ... are targets_[0], targets_[1], ...; node of targets_[i] is -i.
  int usable_order() const { return known_ - 1 < order_ ? known_ - 1 : order_; }

  VecR predicted(double s) const {
    const int n = usable_order() + 1;
    double nodes[kMaxCommandOrder + 1] = {};
    for (int i = 0; i < n; ++i) nodes[i] = -static_cast<double>(i);
    return lagrange_at(nodes, targets_.data(), n, s);
  }

  VecR corrected(double s) const {
    double nodes[kMaxCommandOrder + 1] = {};
    VecR values[kMaxCommandOrder + 1];
    int n = 0;
    nodes[n] = 1.0, values[n++] = next_target_;
    const bool from_switch = switch_s_ > 0.0;  // j0 = 0: the switch point is d_b itself
    if (from_switch) nodes[n] = switch_s_, values[n++] = switch_value_;
    const int wanted = from_switch ? order_ - 1 : order_;  // older targets for p + 1 points
    const int olds = wanted < known_ ? wanted : known_;
    for (int i = 0; i < olds; ++i) nodes[n] = -static_cast<double>(i), values[n++] = targets_[static_cast<std::size_t>(i)];
    return lagrange_at(nodes, values, n, s);
  }

  void end_block() {
    for (int i = kMaxCommandOrder; i > 0; --i) targets_[static_cast<std::size_t>(i)] = targets_[static_cast<std::size_t>(i - 1)];
    if (target_known_) {
      targets_[0] = next_target_;
    } else {
      targets_[0] = last_;  // the prediction stands in until the late target comes
      late_pending_ = true;
      ++late_blocks_;
    }
    if (known_ < kMaxCommandOrder + 1) ++known_;
    j_ = 0;
    target_known_ = false;
  }

  int substeps_ = 1, order_ = 1;
  std::array<VecR, kMaxCommandOrder + 1> targets_{};
  int known_ = 1;  // how many of targets_ are real history (1..4)
  int j_ = 0;
  bool target_known_ = false, late_pending_ = false;
  double switch_s_ = 0.0;
  VecR switch_value_ = VecR::Zero(), next_target_ = VecR::Zero(), last_ = VecR::Zero();
  std::uint32_t late_blocks_ = 0;
};

}  // namespace rths::control
