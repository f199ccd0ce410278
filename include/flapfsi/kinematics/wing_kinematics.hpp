// Wing angle laws (stroke φ, elevation θ, twist ψ as Fourier series), the
// presets of the reference paper (eq. 1, 7) and the wing's motion relative to
// the body: orientation R_BW, angular velocity and acceleration, tip path.
//
// Frames (see docs/method.md): body B (origin at the body's centre of mass;
// x forward, y left, z dorsal), stroke-plane S = B rotated by the stroke-plane
// angle β about body y (R_BS = Ry(β); β > 0 tilts the stroke plane nose-down
// relative to the body x–y plane, so a horizontal stroke plane at a nose-up
// body angle χ has β = χ), wing frame W with origin at the hinge, x chordwise
// towards the leading edge, y spanwise towards the tip, z = x × y.
// Left wing: R_SW = Rz(-φ) Rx(-θ) Ry(-ψ) — φ > 0 sweeps the tip forward,
// θ > 0 moves the tip ventrally (below the stroke plane), ψ is the angle of
// the chord from the stroke plane (ψ = π/2: chord normal to the stroke plane;
// ψ < π/2 in the downstroke raises the leading edge). These signs make the
// paper's laws literal: eq. (1) downstroke in the first half-beat, eq. (7)
// with θa > 0 gives its oval path (below in the downstroke, above in the
// upstroke). The right wing is the mirror image through the body x–z plane.
#pragma once

#include "flapfsi/core/types.hpp"
#include "flapfsi/kinematics/fourier_series.hpp"

#include <string>

namespace flapfsi::kinematics {

enum class WingSide { left, right };
std::string_view to_string(WingSide side);

/// The three Euler angles of one wing as Fourier series in wingbeats (rad).
struct WingAngleLaw {
  FourierSeries stroke;     ///< φ(τ)
  FourierSeries elevation;  ///< θ(τ)
  FourierSeries twist;      ///< ψ(τ)
};

/// Tip-path shapes made from the paper's elevation law (eq. 1b).
enum class PathShape {
  planar,        ///< θ = θ0
  oval,          ///< θ = θ0 + θa sin 2πτ (paper eq. 7)
  u_shaped,      ///< θ = θ0 − θa cos 4πτ: tip high at both stroke ends, low mid-stroke
  figure_eight,  ///< θ = θ0 + θa sin 4πτ: crosses the stroke plane mid-stroke
};
std::string_view to_string(PathShape shape);
/// Parses "planar", "oval", "u_shaped", "figure_eight"; ConfigError otherwise.
PathShape parse_path_shape(std::string_view name);

/// The parameters controllers change while running (all angles in rad).
struct StrokeParameters {
  double stroke_amplitude = 0.0;     ///< Φ: peak-to-peak stroke angle
  double stroke_mean = 0.0;          ///< φ0: mean stroke angle (added to −Φ/2 cos 2πτ)
  double elevation_mean = 0.0;       ///< θ0
  double elevation_amplitude = 0.0;  ///< θa of the chosen path shape
  PathShape path = PathShape::planar;
  double twist_mean = 1.5707963267948966;       ///< ψ0 (paper: π/2)
  double twist_amplitude = 0.7853981633974483;  ///< ψa in ψ = ψ0 − ψa sin 2πτ (paper: π/4)
};

/// The paper's law, eq. (1a–c), with the full elevation series.
WingAngleLaw paper_law(double stroke_amplitude, double theta0, double theta_a1, double theta_b1,
                       double theta_a2, double theta_b2);
/// Law from the controller-facing parameters (checks ranges: Φ in (0, π],
/// |angles| finite); throws ConfigError naming the parameter.
WingAngleLaw make_law(const StrokeParameters& p);

/// Euler angles of a wing and their derivatives with respect to *time in
/// seconds* (rad, rad/s, rad/s²).
struct WingAngles {
  Vec3 angles = Vec3::Zero();  ///< (φ, θ, ψ)
  Vec3 rates = Vec3::Zero();
  Vec3 accels = Vec3::Zero();
};

/// Pose and motion of a wing relative to the body, all in body axes.
struct WingMotion {
  Mat3 R_BW = Mat3::Identity();   ///< wing orientation in the body frame
  Vec3 p_BH = Vec3::Zero();       ///< hinge (wing-frame origin) in B, m
  Vec3 w_BW_B = Vec3::Zero();     ///< angular velocity of W relative to B, in B, rad/s
  Vec3 dw_BW_B = Vec3::Zero();    ///< its time derivative in B, rad/s²
  WingAngles angles;
};

/// Orientation, angular velocity and acceleration of the LEFT wing in the
/// stroke-plane frame from its Euler angles (exact, no differencing).
void left_wing_rotation(const WingAngles& a, Mat3& R_SW, Vec3& w_SW_S, Vec3& dw_SW_S);

/// Mirror through the body x–z plane: M = diag(1, -1, 1).
inline Mat3 mirror_y() { return Eigen::Vector3d(1.0, -1.0, 1.0).asDiagonal(); }

}  // namespace flapfsi::kinematics
