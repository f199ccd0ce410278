// Flyer morphology: wing planform (chord distribution or outline), mass
// properties of body and wings, and the hummingbird-hawkmoth preset of the
// reference paper. Lengths in m, masses in kg, inertias in kg m².
#pragma once

#include "flapfsi/core/types.hpp"
#include "flapfsi/kinematics/flapping.hpp"
#include "flapfsi/kinematics/surface_mesh.hpp"

#include <string>
#include <vector>

namespace flapfsi::kinematics {

/// A closed planform outline, one (x, y) point per row (see surface_mesh.hpp).
using Outline2 = PlanformOutline;

/// A planform in the wing frame: y spanwise from the hinge (0) to the tip
/// (length), x chordwise, leading edge at x_le(y) >= trailing edge x_te(y);
/// the twist axis is the y axis. Piecewise linear between spanwise stations.
class WingPlanform {
 public:
  /// From chords at nondimensional stations r̂ = y/length in [0, 1]
  /// (increasing, first 0, last 1); the twist axis sits at
  /// `pitch_axis_fraction` of the chord behind the leading edge.
  static WingPlanform from_chord_distribution(double length_m, const std::vector<double>& r_hat,
                                              const std::vector<double>& chord_m,
                                              double pitch_axis_fraction = 0.25);
  /// From a closed outline (x chordwise, y spanwise; not repeating the first
  /// point). Each spanwise line must cut it at most twice; y from 0 to length.
  static WingPlanform from_outline(const Outline2& outline);
  /// Hawkmoth-like planform: Ellington's (1984) beta-function chord
  /// distribution with first-moment radius r̂1 (default 0.45, typical of
  /// hawkmoths) and r̂2 from his fit r̂2 = 0.929 r̂1^0.732, scaled to the
  /// mean chord.
  /// Rectangle of the given span and chord.
  static WingPlanform rectangle(double length_m, double chord_m, double pitch_axis_fraction = 0.25);
  static WingPlanform hawkmoth_like(double length_m, double mean_chord_m, double r1_hat = 0.45,
                                    int stations = 41);

  double length() const { return y_.back(); }
  double area() const;
  double mean_chord() const { return area() / length(); }
  /// Ellington's nondimensional radius r̂_k = (∫ c y^k dy / (S R^k))^(1/k).
  double radius_hat(int k) const;
  /// ∫∫ x^a y^b dA over the planform (a, b >= 0, a <= 3, b <= 3), exact.
  double moment(int a, int b) const;
  double chord_at(double y) const;
  double x_le_at(double y) const;
  double x_te_at(double y) const;
  /// Counter-clockwise outline, tip and root chords of zero length as one point.
  Outline2 outline() const;

  const std::vector<double>& stations() const { return y_; }

 private:
  WingPlanform(std::vector<double> y, std::vector<double> x_le, std::vector<double> x_te);
  std::vector<double> y_, x_le_, x_te_;
};

/// Mass, centre of mass and inertia about the centre of mass, in a part's frame.
struct MassProperties {
  double mass_kg = 0.0;
  Vec3 com = Vec3::Zero();
  Mat3 inertia_com = Mat3::Zero();
};

/// Uniform thin plate over the planform (z = 0).
MassProperties plate_mass_properties(const WingPlanform& planform, double mass_kg);
/// Solid homogeneous ellipsoid with semi-axes (a, b, c) along x, y, z, centred at the origin.
MassProperties ellipsoid_mass_properties(double mass_kg, const Vec3& semi_axes_m);
/// Checks a mass and inertia tensor (mass > 0 or, where allowed, == 0;
/// inertia symmetric positive definite and physically realisable); throws
/// ConfigError naming `what`.
void check_mass_properties(const MassProperties& m, const std::string& what, bool allow_zero_mass);

struct BodyMorphology {
  double mass_kg = 0.0;
  Vec3 semi_axes_m = Vec3::Zero();  ///< ellipsoid body shape, centred at the CoM
  Mat3 inertia_com_B = Mat3::Zero();
};

struct WingMorphology {
  WingMorphology(WingPlanform pf, double mass, double thickness)
      : planform(std::move(pf)), mass_kg(mass), thickness_m(thickness) {}
  WingPlanform planform;
  double mass_kg = 0.0;       ///< one wing
  double thickness_m = 0.0;   ///< for surface meshes only
  MassProperties mass_properties() const { return plate_mass_properties(planform, mass_kg); }
};

/// A flyer: body, a pair of mirrored wings, hinge, stroke plane, frequency.
struct FlyerMorphology {
  FlyerMorphology(std::string name_, BodyMorphology body_, WingMorphology wing_)
      : name(std::move(name_)), body(body_), wing(std::move(wing_)) {}
  std::string name;
  BodyMorphology body;
  WingMorphology wing;         ///< the left wing; the right one is its mirror image
  Vec3 p_BH_left = Vec3::Zero();
  double stroke_plane_angle_rad = 0.0;
  double frequency_hz = 0.0;
  double body_angle_hover_rad = 0.0;  ///< nose-up body angle used to start from hover
  StrokeParameters hover_stroke;      ///< a starting point for hover trim

  double total_mass() const { return body.mass_kg + 2.0 * wing.mass_kg; }
  /// Mass of both wings over the total mass.
  double wing_mass_ratio() const { return 2.0 * wing.mass_kg / total_mass(); }
  /// Same flyer with a different wing mass ratio at the same total mass.
  FlyerMorphology with_wing_mass_ratio(double ratio) const;
  FlappingConfig flapping_config() const;
  void validate() const;
};

/// The hummingbird hawkmoth of the reference paper: L = 20.2 mm, M = 0.21 g,
/// wings 4.66 % of M (both), f = 70 Hz, Φ = 115°. Values the paper does not
/// give are documented in morphology.cpp and docs/method.md.
FlyerMorphology macroglossum_stellatarum();

}  // namespace flapfsi::kinematics

namespace flapfsi::kinematics {
/// Body surface (ellipsoid) in the body frame.
TriangleMesh body_surface_mesh(const FlyerMorphology& flyer, int n_lat = 24, int n_lon = 32);
/// Wing surface (thin plate of the planform, wing thickness) in its wing frame;
/// the right wing is the mirror image of the left.
TriangleMesh wing_surface_mesh(const FlyerMorphology& flyer, WingSide side);
}  // namespace flapfsi::kinematics
