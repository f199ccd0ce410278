// Hover trim: residuals, a free periodic hover that holds position, and a
// clear failure when the flyer cannot hover.
#include "catch.hpp"

#include "flapfsi/aero/quasi_steady.hpp"
#include "flapfsi/core/error.hpp"
#include "flapfsi/core/units.hpp"
#include "flapfsi/sim/simulation.hpp"
#include "flapfsi/sim/trim.hpp"

#include <cmath>

using namespace flapfsi;
using namespace flapfsi::sim;

TEST_CASE("tethered trim balances the weight with no mean horizontal force or pitching moment") {
  auto m = kinematics::macroglossum_stellatarum();
  aero::QuasiSteadyModel qs(m, {});
  const TrimResult t = trim_hover(m, m.hover_stroke, m.body_angle_hover_rad, qs, 9.80665);
  INFO("Φ " << rad_to_deg(t.stroke.stroke_amplitude) << " deg, φ0 " << rad_to_deg(t.stroke.stroke_mean)
            << " deg, χ " << rad_to_deg(t.body_angle_rad) << " deg, residual " << t.residual_norm());
  REQUIRE(t.residual_norm() < 1e-6);
  const CycleMean cm = tethered_cycle_mean(m, t.stroke, t.body_angle_rad, qs, 200);
  const double W = m.total_mass() * 9.80665;
  REQUIRE(cm.force_W.z() == Approx(W).epsilon(1e-6));
  REQUIRE(std::abs(cm.force_W.x()) < 1e-6 * W);
}

TEST_CASE("trimmed free hover holds position within 5 % of the wing length over 10 beats") {
  for (double ratio : {0.0466, 0.0}) {
    const auto m = kinematics::macroglossum_stellatarum().with_wing_mass_ratio(ratio);
    double max_disp = 0.0;
    Vec3 p0 = Vec3::Zero();
    bool first = true;
    auto sim = Simulation::builder()
                   .flyer(m)
                   .dofs(dynamics::DofMask::longitudinal())
                   .trim_hover(true)
                   .duration_beats(10)
                   .observer([&](const StepRecord& r) {
                     if (first) p0 = r.state.p_WB;
                     first = false;
                     max_disp = std::max(max_disp, (r.state.p_WB - p0).norm());
                   })
                   .build();
    REQUIRE(sim.trim().has_value());
    REQUIRE(sim.trim()->periodic);
    INFO("wing mass ratio " << ratio << ": mean force residual " << sim.trim()->residual_norm());
    REQUIRE(sim.trim()->residual_norm() < 1e-6);
    sim.run();
    const double L = m.wing.planform.length();
    INFO("largest displacement " << max_disp * 1e3 << " mm");
    REQUIRE(max_disp < 0.05 * L);
  }
}

TEST_CASE("a flyer too heavy for its wings gets a clear trim failure") {
  auto m = kinematics::macroglossum_stellatarum();
  aero::QuasiSteadyModel qs(m, {});
  REQUIRE_THROWS_WITH(trim_hover(m, m.hover_stroke, m.body_angle_hover_rad, qs, 9.80665 * 20.0),
                      flapfsi_test::contains("cannot hover"));
}
