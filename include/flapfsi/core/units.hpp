// Angle units. Case files mark degrees in the key name (`_deg`); code works in
// radians, and these are the only conversions.
#pragma once

namespace flapfsi {

inline constexpr double pi = 3.14159265358979323846;
inline constexpr double two_pi = 2.0 * pi;

constexpr double deg_to_rad(double deg) { return deg * (pi / 180.0); }
constexpr double rad_to_deg(double rad) { return rad * (180.0 / pi); }

/// Standard gravity, m/s^2 (CGPM 1901).
inline constexpr double standard_gravity_mps2 = 9.80665;

}  // namespace flapfsi
