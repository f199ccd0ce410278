// The FSI predictor/corrector: exact for constant loads, second order for
// state-dependent loads, and Aitken relaxation converging faster than a
// constant under-relaxation.
#include "catch.hpp"

#include "flapfsi/core/error.hpp"
#include "flapfsi/dynamics/integrators.hpp"

#include <cmath>
#include <memory>

using namespace flapfsi;
using namespace flapfsi::dynamics;

namespace {
constexpr double mass = 2.0, stiffness = 50.0, damping = 0.8;

std::unique_ptr<MultibodyFlyer> point_body(double g) {
  kinematics::MassProperties body{mass, Vec3::Zero(), Mat3::Identity() * 0.1};
  kinematics::MassProperties none{0.0, Vec3::Zero(), Mat3::Zero()};
  kinematics::StrokeParameters sp;
  sp.stroke_amplitude = 1.0;
  auto kin = std::make_shared<kinematics::FlappingKinematics>(
      kinematics::FlappingConfig{1.0, 0.0, Vec3::Zero(), std::nullopt, 0.1}, kinematics::make_law(sp));
  return std::make_unique<MultibodyFlyer>(body, none, none, kin, DofMask::free6(), g);
}

// A spring and damper on the body along x: the "flow" of this test.
WrenchArray spring_loads(const BodyState& s) {
  WrenchArray w{};
  w[0].force_W = Vec3(-stiffness * s.p_WB.x() - damping * s.v_WB_W.x(), 0.0, 0.0);
  w[0].point_W = s.p_WB;
  return w;
}

double exact_x(double t) {
  // x(0) = 1, v(0) = 0 for m x'' + c x' + k x = 0.
  const double z = damping / (2.0 * std::sqrt(stiffness * mass));
  const double wn = std::sqrt(stiffness / mass), wd = wn * std::sqrt(1.0 - z * z);
  return std::exp(-z * wn * t) * (std::cos(wd * t) + z * wn / wd * std::sin(wd * t));
}

struct RunResult {
  double error;
  double mean_iterations;
};

RunResult run_spring(double dt, std::unique_ptr<Relaxation> relax) {
  auto f = point_body(0.0);
  BodyState s;
  s.p_WB.x() = 1.0;
  CoupledStepper st(*f, s, spring_loads(s), std::move(relax));
  const int n = static_cast<int>(std::lround(2.0 / dt));
  long iters = 0;
  for (int i = 0; i < n; ++i) {
    st.begin_step(dt);
    st.predict();
    do {
      st.correct(spring_loads(st.iterate()));
      REQUIRE(st.iterations() < 200);
    } while (st.change() > 1e-13);
    iters += st.iterations();
    st.accept();
  }
  return {std::abs(st.state().p_WB.x() - exact_x(st.state().t_s)), static_cast<double>(iters) / n};
}
}  // namespace

TEST_CASE("predictor/corrector is exact for free fall") {
  auto f = point_body(9.81);
  BodyState s;
  CoupledStepper st(*f, s, WrenchArray{});
  const double dt = 0.01;
  for (int i = 0; i < 100; ++i) {
    st.begin_step(dt);
    st.predict();
    st.correct(WrenchArray{});
    st.correct(WrenchArray{});
    REQUIRE(st.change() < 1e-15);
    st.accept();
  }
  REQUIRE(st.state().p_WB.z() == Approx(-0.5 * 9.81 * 1.0).epsilon(1e-12));
  REQUIRE(st.state().v_WB_W.z() == Approx(-9.81).epsilon(1e-12));
}

TEST_CASE("strongly coupled spring-damper: second order in time, Aitken beats constant relaxation") {
  const RunResult a = run_spring(0.01, std::make_unique<ConstantRelaxation>(0.5));
  const RunResult b = run_spring(0.005, std::make_unique<ConstantRelaxation>(0.5));
  const double order = std::log2(a.error / b.error);
  INFO("errors " << a.error << " -> " << b.error << ", order " << order);
  REQUIRE(order == Approx(2.0).margin(0.15));
  const RunResult c = run_spring(0.01, std::make_unique<AitkenRelaxation>(0.5));
  INFO("mean iterations: constant 0.5 -> " << a.mean_iterations << ", Aitken -> " << c.mean_iterations);
  REQUIRE(c.error == Approx(a.error).epsilon(1e-6));
  REQUIRE(c.mean_iterations < 0.7 * a.mean_iterations);
}

TEST_CASE("stepper misuse is reported") {
  auto f = point_body(0.0);
  CoupledStepper st(*f, BodyState{}, WrenchArray{});
  REQUIRE_THROWS_WITH(st.predict(), flapfsi_test::contains("before begin_step"));
  st.begin_step(0.01);
  REQUIRE_THROWS_WITH(st.accept(), flapfsi_test::contains("at least one correct()"));
  REQUIRE_THROWS_AS(ConstantRelaxation(1.5), ConfigError);
}
