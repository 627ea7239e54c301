#pragma once
// A band-pass filter around one frequency, for several channels at once: two identical
// second-order sections in cascade (the bilinear transform, pre-warped so that the centre is
// exact: unit gain and zero phase there). The energy indicator (energy_indicator.hpp) passes
// every signal it multiplies through the same filter, so the products keep their meaning in the
// band and the rest of the spectrum (other modes) drops out.
//
// Each section: H(z) = b0 (1 - z^-2) / (1 + a1 z^-1 + a2 z^-2), b0 = a / (1 + a),
// a1 = -2 cos(w0) / (1 + a), a2 = (1 - a) / (1 + a), a = sin(w0) / (2 q), w0 = omega dt; run in
// direct form II with both sections' b0 applied once, at the output.
// In continuous time each section is 1 / (1 + j q (x - 1/x)), x = frequency / omega: the pair is
// at half power where |x - 1/x| = 0.644 / q (q = 1.5: x = 0.81 and 1.24), and a mode at omega / 2.6
// comes through at -21.6 dB (q = 1.5).
//
// Where no band can be designed (omega not positive, or within 10 % of the Nyquist frequency
// pi / dt), the filter passes everything unchanged: pass_through() says so.
// Cost: 9 multiplies or adds per channel per sample; no heap.

#include <Eigen/Core>
#include <cmath>

namespace rths::control {

template <int Channels>
class BandPass {
 public:
  using Vec = Eigen::Matrix<double, Channels, 1>;

  // Precondition: dt_s > 0, q > 0 (the caller checked its configuration). Clears the state.
  void design(double omega_rad_s, double q, double dt_s) {
    const double w0 = omega_rad_s * dt_s;
    pass_through_ = !(w0 > 0.0 && w0 < 0.9 * kPi);
    if (!pass_through_) {
      const double a = std::sin(w0) / (2.0 * q);
      gain_ = (a / (1.0 + a)) * (a / (1.0 + a));
      a1_ = -2.0 * std::cos(w0) / (1.0 + a);
      a2_ = (1.0 - a) / (1.0 + a);
    }
    reset();
  }
  void reset() {
    for (auto& s : state_) s.setZero();
  }
  bool pass_through() const { return pass_through_; }

  // One sample of every channel.
  Vec step(const Vec& x) {
    if (pass_through_) return x;
    return gain_ * section(section(x, state_[0], state_[1]), state_[2], state_[3]);
  }

 private:
  static constexpr double kPi = 3.14159265358979323846;

  // Direct form II without b0: w = x - a1 w1 - a2 w2, y = w - w2.
  Vec section(const Vec& x, Vec& w1, Vec& w2) const {
    const Vec w = x - a1_ * w1 - a2_ * w2;
    const Vec y = w - w2;
    w2 = w1;
    w1 = w;
    return y;
  }

  bool pass_through_ = true;
  double gain_ = 0.0, a1_ = 0.0, a2_ = 0.0;  // gain: b0 of both sections
  Vec state_[4] = {Vec::Zero(), Vec::Zero(), Vec::Zero(), Vec::Zero()};
};

}  // namespace rths::control
