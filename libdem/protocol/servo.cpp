#include "libdem/protocol/servo.hpp"

#include <algorithm>
#include <cmath>

namespace dem {

Mat3 servo_strain_rate(const ServoTargets& t, const Mat3& stress) {
  Mat3 D = Mat3::Zero();
  for (int a = 0; a < 3; ++a) {
    if (!t.stress_controlled[a]) {
      D(a, a) = t.strain_rate[a];
      continue;
    }
    const double scale = std::max(std::abs(t.stress[a]), 1.0);
    // Too little compression (sigma above a negative target) -> compress (D < 0).
    const double error = (stress(a, a) - t.stress[a]) / scale;
    if (std::abs(error) <= t.dead_band) continue;
    D(a, a) = -t.max_strain_rate * std::clamp(t.gain * error, -1.0, 1.0);
  }
  return D;
}

double inertial_strain_rate(double inertial_number, double diameter, double density,
                            double pressure) {
  return inertial_number / diameter * std::sqrt(std::max(pressure, 0.0) / density);
}

}  // namespace dem
