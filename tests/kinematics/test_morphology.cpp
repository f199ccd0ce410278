// Planforms and mass properties against closed forms; the hawkmoth preset.
#include "catch.hpp"

#include "flapfsi/core/error.hpp"
#include "flapfsi/core/units.hpp"
#include "flapfsi/kinematics/morphology.hpp"

#include <cmath>

using namespace flapfsi;
using namespace flapfsi::kinematics;

TEST_CASE("rectangular plate: area, radii of gyration and inertia in closed form") {
  const double L = 0.02, c = 0.006, m = 5e-6;
  const WingPlanform pf = WingPlanform::rectangle(L, c, 0.25);
  REQUIRE(pf.area() == Approx(L * c).epsilon(1e-14));
  REQUIRE(pf.radius_hat(1) == Approx(0.5).epsilon(1e-14));
  REQUIRE(pf.radius_hat(2) == Approx(1.0 / std::sqrt(3.0)).epsilon(1e-14));
  REQUIRE(pf.radius_hat(3) == Approx(std::pow(0.25, 1.0 / 3.0)).epsilon(1e-14));
  const MassProperties mp = plate_mass_properties(pf, m);
  REQUIRE(mp.com.x() == Approx(-0.25 * c).epsilon(1e-13));
  REQUIRE(mp.com.y() == Approx(0.5 * L).epsilon(1e-13));
  REQUIRE(mp.inertia_com(0, 0) == Approx(m * L * L / 12).epsilon(1e-12));
  REQUIRE(mp.inertia_com(1, 1) == Approx(m * c * c / 12).epsilon(1e-12));
  REQUIRE(mp.inertia_com(2, 2) == Approx(m * (L * L + c * c) / 12).epsilon(1e-12));
  REQUIRE(std::abs(mp.inertia_com(0, 1)) < 1e-12 * mp.inertia_com(0, 0));
  REQUIRE_NOTHROW(check_mass_properties(mp, "plate", false));
}

TEST_CASE("a planform from an outline equals the same planform from chords") {
  // Trapezoid: chord 8 mm at the root to 4 mm at the tip, straight leading edge.
  Outline2 o(4, 2);
  o << 0.0, 0.0, 0.0, 0.02, -0.004, 0.02, -0.008, 0.0;
  const WingPlanform a = WingPlanform::from_outline(o);
  const WingPlanform b = WingPlanform::from_chord_distribution(0.02, {0.0, 1.0}, {0.008, 0.004}, 0.0);
  REQUIRE(a.area() == Approx(0.5 * (0.008 + 0.004) * 0.02).epsilon(1e-13));
  for (int i = 0; i <= 2; ++i)
    for (int j = 0; j <= 2; ++j) REQUIRE(a.moment(i, j) == Approx(b.moment(i, j)).epsilon(1e-12).margin(1e-20));
  // A spanwise line that cuts the outline four times is rejected.
  Outline2 zig(6, 2);
  zig << 0, 0, 0, 0.02, -0.002, 0.01, -0.004, 0.02, -0.006, 0.0, -0.003, 0.005;
  REQUIRE_THROWS_WITH(WingPlanform::from_outline(zig), flapfsi_test::contains("at most twice"));
}

TEST_CASE("hawkmoth-like planform has the requested mean chord and about the requested r1") {
  const WingPlanform pf = WingPlanform::hawkmoth_like(20.2e-3, 7.93e-3, 0.45, 81);
  REQUIRE(pf.mean_chord() == Approx(7.93e-3).epsilon(1e-12));
  // Piecewise-linear sampling of the beta function shifts r̂1 slightly.
  REQUIRE(pf.radius_hat(1) == Approx(0.45).margin(0.005));
  REQUIRE(pf.radius_hat(2) == Approx(0.929 * std::pow(0.45, 0.732)).margin(0.005));
  REQUIRE(pf.chord_at(0.0) == 0.0);
  REQUIRE(pf.outline().rows() == 81 + 79);
}

TEST_CASE("the Macroglossum stellatarum preset carries the paper's numbers") {
  const FlyerMorphology f = macroglossum_stellatarum();
  REQUIRE(f.total_mass() == Approx(0.21e-3).epsilon(1e-12));
  REQUIRE(f.wing_mass_ratio() == Approx(0.0466).epsilon(1e-12));
  REQUIRE(f.wing.planform.length() == Approx(20.2e-3).epsilon(1e-12));
  REQUIRE(f.frequency_hz == 70.0);
  REQUIRE(f.hover_stroke.stroke_amplitude == Approx(deg_to_rad(115.0)));
  // Re = 2ΦfL c̄ / ν ≈ 3000 by construction of c̄.
  const double Re = 2 * deg_to_rad(115.0) * 70.0 * 20.2e-3 * f.wing.planform.mean_chord() / 1.5e-5;
  REQUIRE(Re == Approx(3000.0).epsilon(1e-9));
  const FlyerMorphology massless = f.with_wing_mass_ratio(0.0);
  REQUIRE(massless.wing.mass_kg == 0.0);
  REQUIRE(massless.total_mass() == Approx(f.total_mass()).epsilon(1e-14));
  REQUIRE_THROWS_WITH(f.with_wing_mass_ratio(-0.1), flapfsi_test::contains("flyer.wing_mass_ratio"));
}

TEST_CASE("mass properties that no body can have are rejected") {
  MassProperties m;
  m.mass_kg = -1.0;
  m.inertia_com = Mat3::Identity();
  REQUIRE_THROWS_WITH(check_mass_properties(m, "body", false), flapfsi_test::contains("body: mass must be > 0 kg, got -1"));
  m.mass_kg = 1.0;
  m.inertia_com(0, 1) = 0.1;
  REQUIRE_THROWS_WITH(check_mass_properties(m, "body", false), flapfsi_test::contains("symmetric"));
  m.inertia_com = Vec3(1.0, 1.0, -0.5).asDiagonal();
  REQUIRE_THROWS_WITH(check_mass_properties(m, "body", false), flapfsi_test::contains("positive definite"));
  m.inertia_com = Vec3(1.0, 1.0, 3.0).asDiagonal();
  REQUIRE_THROWS_WITH(check_mass_properties(m, "body", false), flapfsi_test::contains("triangle"));
  REQUIRE_THROWS_AS(ellipsoid_mass_properties(0.0, Vec3(1, 1, 1)), ConfigError);
  REQUIRE_THROWS_AS(WingPlanform::from_chord_distribution(0.02, {0.0, 0.5}, {0.01, 0.01}), ConfigError);
}

TEST_CASE("surface meshes of the hawkmoth: closed, outward, with the right volume") {
  const FlyerMorphology f = macroglossum_stellatarum();
  const TriangleMesh body = body_surface_mesh(f, 48, 64);
  REQUIRE(body.is_closed_and_consistently_oriented());
  // The inscribed polyhedron converges at second order: 2.6e-3 low at 48 x 64.
  const Vec3 ax = f.body.semi_axes_m;
  REQUIRE(body.signed_volume() == Approx(4.0 / 3.0 * pi * ax.prod()).epsilon(5e-3));
  for (WingSide side : {WingSide::left, WingSide::right}) {
    const TriangleMesh w = wing_surface_mesh(f, side);
    REQUIRE(w.is_closed_and_consistently_oriented());
    REQUIRE(w.signed_volume() == Approx(f.wing.planform.area() * f.wing.thickness_m).epsilon(1e-10));
    REQUIRE((side == WingSide::left ? 1.0 : -1.0) * w.centroid_of_area().y() > 0.0);
  }
}
