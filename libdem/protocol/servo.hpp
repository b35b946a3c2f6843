#pragma once
// Servo control of the periodic cell: each diagonal component of the cell's velocity gradient is
// either prescribed (strain-rate control) or adjusted from the stress error (stress control).
// Off-diagonal components are held at zero rate.
#include <array>

#include "libdem/core/vec.hpp"

namespace dem {

struct ServoTargets {
  std::array<bool, 3> stress_controlled = {true, true, true};  // the mask
  Vec3 stress = Vec3::Zero();       // target sigma_aa (Pa, tension positive) where controlled
  Vec3 strain_rate = Vec3::Zero();  // prescribed D_aa (1/s) where not controlled
  double gain = 10.0;               // rate = -gain * cap * (sigma - target)/|target|, clipped
  double max_strain_rate = 100.0;   // the cap, 1/s
  double dead_band = 0;             // |relative error| below which the cell is held still, so
                                    // the packing relaxes at fixed volume instead of being stirred
};

// The cell velocity gradient D (diagonal) for the next step, given the current stress.
Mat3 servo_strain_rate(const ServoTargets& targets, const Mat3& stress);

// Strain-rate cap that keeps the inertial number I = rate d sqrt(rho/p) at `inertial_number`.
double inertial_strain_rate(double inertial_number, double diameter, double density,
                            double pressure);

}  // namespace dem
