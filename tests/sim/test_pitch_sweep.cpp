// Pitching moment vs forward speed at fixed wing-plane angles (reference
// paper, Fig. 3): the sweep of examples/pitch_moment_sweep against a direct
// tethered cycle mean, the plane-angle and wind sign conventions, and the
// paper's claim that the induced pitch-up moment grows almost linearly with
// forward speed.
#include "catch.hpp"

#include "flapfsi/sim/pitch_sweep.hpp"

#include "flapfsi/aero/quasi_steady.hpp"
#include "flapfsi/core/error.hpp"
#include "flapfsi/core/units.hpp"
#include "flapfsi/kinematics/morphology.hpp"
#include "flapfsi/sim/trim.hpp"

#include <cmath>
#include <cstddef>
#include <vector>

using namespace flapfsi;
using sim::PitchSweepPoint;

namespace {
std::vector<double> speeds_0_to_4() {
  std::vector<double> v;
  for (int i = 0; i <= 8; ++i) v.push_back(0.5 * i);
  return v;
}
}  // namespace

TEST_CASE("pitch moment sweep: forward speed induces a nose-up moment, almost linear in speed") {
  const auto morph = kinematics::macroglossum_stellatarum();
  const std::vector<double> planes_deg{0.0, 20.0};
  const std::vector<double> speeds = speeds_0_to_4();
  std::vector<double> planes;
  for (double g : planes_deg) planes.push_back(deg_to_rad(g));
  const int samples = 200;
  const auto sweep = sim::pitch_moment_sweep(morph, planes, speeds, {}, samples);
  REQUIRE(sweep.size() == planes.size() * speeds.size());

  for (std::size_t k = 0; k < planes.size(); ++k) {
    INFO("plane angle " << planes_deg[k] << " deg");
    const PitchSweepPoint* row = &sweep[k * speeds.size()];

    // (a) v = 0 is the plain tethered cycle mean of the flyer with its stroke
    // plane at body angle + plane angle, in still air.
    kinematics::FlyerMorphology f = morph;
    f.stroke_plane_angle_rad = morph.body_angle_hover_rad + planes[k];
    aero::QuasiSteadyModel qs(f, {});
    const sim::CycleMean direct =
        sim::tethered_cycle_mean(f, morph.hover_stroke, morph.body_angle_hover_rad, qs, samples);
    REQUIRE(row[0].speed_mps == 0.0);
    REQUIRE(row[0].pitch_up_moment_Nm == Approx(-direct.moment_y).epsilon(1e-12));
    REQUIRE(row[0].force_W.z() == Approx(direct.force_W.z()).epsilon(1e-12));
    REQUIRE(row[0].force_W.x() == Approx(direct.force_W.x()).epsilon(1e-12).margin(1e-15));

    // Sign convention of the plane angle: a planar, fore-aft symmetric stroke
    // in still air gives a mean force normal to the stroke plane, so the force
    // leans forward by exactly the plane angle (positive = forward tilt).
    REQUIRE(std::atan2(row[0].force_W.x(), row[0].force_W.z()) == Approx(planes[k]).margin(1e-6));

    std::vector<double> m;
    for (std::size_t i = 0; i < speeds.size(); ++i) {
      m.push_back(row[i].pitch_up_moment_Nm);
      INFO("v = " << speeds[i] << " m/s: pitch-up moment " << row[i].pitch_up_moment_Nm
                  << " N m, Fx " << row[i].force_W.x() << " N");
      if (i == 0) continue;
      // Sign convention of the wind: flying forward through still air, the
      // aerodynamic force is pushed backwards, more so the faster.
      REQUIRE(row[i].force_W.x() < row[i - 1].force_W.x());
      // (b) the induced pitch-up moment M(v) - M(0) is positive and grows
      // with speed (measured: about 3.2e-6 N m per 0.5 m/s at both angles).
      REQUIRE(m[i] - m[0] > 0.0);
      REQUIRE(m[i] > m[i - 1]);
    }

    // (c) "almost linearly": a straight line through M(v) over 0-4 m/s.
    // Measured: slope 7.03e-6 N m/(m/s), R² = 0.9995 at 0 deg;
    //           slope 7.66e-6 N m/(m/s), R² = 0.9975 at 20 deg.
    const auto fit = sim::fit_line(speeds, m);
    INFO("slope " << fit.slope << " N m/(m/s), R^2 " << fit.r_squared);
    REQUIRE(fit.slope > 0.0);
    REQUIRE(fit.r_squared > 0.95);
    // The slope is of the order of the measured one (guards against a sign or
    // unit slip that keeps the line straight).
    REQUIRE(fit.slope == Approx(7.3e-6).epsilon(0.1));
  }
}

TEST_CASE("line fit: exact for a line, R^2 below 1 otherwise") {
  const std::vector<double> x{0.0, 1.0, 2.0, 3.0};
  const auto exact = sim::fit_line(x, {1.0, 3.0, 5.0, 7.0});
  REQUIRE(exact.slope == Approx(2.0).epsilon(1e-14));
  REQUIRE(exact.intercept == Approx(1.0).epsilon(1e-14));
  REQUIRE(exact.r_squared == Approx(1.0).epsilon(1e-14));
  // y = x² on 0..3: slope 3, intercept −1, SS_res = 4, SS_tot = 49.
  const auto quad = sim::fit_line(x, {0.0, 1.0, 4.0, 9.0});
  REQUIRE(quad.slope == Approx(3.0).epsilon(1e-14));
  REQUIRE(quad.intercept == Approx(-1.0).epsilon(1e-14));
  REQUIRE(quad.r_squared == Approx(1.0 - 4.0 / 49.0).epsilon(1e-14));
  REQUIRE(std::isnan(sim::fit_line(x, {2.0, 2.0, 2.0, 2.0}).r_squared));
  REQUIRE_THROWS_AS(sim::fit_line({1.0, 1.0}, {0.0, 1.0}), NumericalError);
  REQUIRE_THROWS_AS(sim::fit_line({1.0}, {0.0}), DimensionError);
}
