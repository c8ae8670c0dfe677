#pragma once
// d/dt of a signal through a first-order filter, D(s) = s / (tau s + 1). The
// backstepping laws (29), (32), (40), (43) need the time derivatives of the
// virtual controls sin(theta_d), theta_2d, sin(phi_d), phi_2d; the paper does
// not give them in closed form (they depend on u1_dot and the angular rates),
// so they are estimated numerically, as in command-filtered backstepping.

#include <cmath>

namespace tgboa::control {

class FilteredDerivative {
 public:
  FilteredDerivative(double time_constant_s, double step_s) noexcept
      : alpha_(1.0 - std::exp(-step_s / time_constant_s)), gain_per_s_(alpha_ / step_s) {}

  void reset() noexcept { primed_ = false; }

  // Feeds the next sample (one per step) and returns the derivative estimate;
  // a ramp of slope s gives exactly s once the filter has settled. The first
  // sample after reset() returns 0, so a controller that starts on a non-zero
  // virtual control does not see a spike.
  double update(double value) noexcept {
    if (!primed_) {
      lowpass_ = value;
      primed_ = true;
      return 0.0;
    }
    const double rate = gain_per_s_ * (value - lowpass_);
    lowpass_ += alpha_ * (value - lowpass_);
    return rate;
  }

 private:
  double alpha_;
  double gain_per_s_;
  double lowpass_ = 0.0;
  bool primed_ = false;
};

}  // namespace tgboa::control
