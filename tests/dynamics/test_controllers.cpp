// Controllers: the paper's alternating-k_θ pitch control logic and a PID
// altitude hold on a flyer with a simple lift law.
#include "catch.hpp"

#include "flapfsi/core/error.hpp"
#include "flapfsi/core/units.hpp"
#include "flapfsi/dynamics/controllers.hpp"
#include "flapfsi/dynamics/integrators.hpp"

#include <cmath>
#include <memory>

using namespace flapfsi;
using namespace flapfsi::dynamics;
using kinematics::StrokeParameters;

namespace {
std::shared_ptr<kinematics::FlappingKinematics> make_kin(double f = 70.0) {
  StrokeParameters sp;
  sp.stroke_amplitude = deg_to_rad(115.0);
  auto kin = std::make_shared<kinematics::FlappingKinematics>(
      kinematics::FlappingConfig{f, 0.0, Vec3::Zero(), std::nullopt, 0.1}, kinematics::make_law(sp));
  kin->remember_parameters(sp);
  return kin;
}

// Cycle-averaged lift proportional to the square of the current stroke
// amplitude target — a stand-in for aerodynamics in this test only.
class AmplitudeLift : public LoadModel {
 public:
  AmplitudeLift(const kinematics::FlappingKinematics& k, double weight_N) : k_(k), weight_(weight_N) {}
  WrenchArray loads(double, const PartArray& parts) override {
    const double phi = k_.parameters(kinematics::WingSide::left)->stroke_amplitude;
    WrenchArray w{};
    w[0].force_W = Vec3(0.0, 0.0, weight_ * std::pow(phi / deg_to_rad(115.0), 2));
    w[0].point_W = parts[0].com_W;
    return w;
  }

 private:
  const kinematics::FlappingKinematics& k_;
  double weight_;
};
}  // namespace

TEST_CASE("forward pitch controller: pitch-down stage, then θa = k v with alternating k") {
  auto kin = make_kin();
  ForwardPitchController::Params p;
  p.target_body_angle_rad = deg_to_rad(20.0);
  p.k_up_rad_per_mps = 0.4;
  p.k_down_rad_per_mps = 0.1;
  ForwardPitchController c(p);
  BodyState s;
  s.q_WB = quaternion_from_euler({0.0, -deg_to_rad(40.0), 0.0});  // 40° nose up
  c.update(s, *kin);
  REQUIRE(c.stage() == ForwardPitchController::Stage::pitch_down);
  REQUIRE(kin->parameters(kinematics::WingSide::left)->elevation_amplitude == Approx(deg_to_rad(10.0)));
  REQUIRE(kin->parameters(kinematics::WingSide::left)->path == kinematics::PathShape::oval);
  // Body angle reaches the target: speed tracking starts.
  s.t_s = 0.01;
  s.q_WB = quaternion_from_euler({0.0, -deg_to_rad(19.0), 0.0});
  s.v_WB_W.x() = 0.5;
  s.w_WB_B.y() = -1.0;  // nose-up rate +1 rad/s -> the larger k
  c.update(s, *kin);
  REQUIRE(c.stage() == ForwardPitchController::Stage::speed_tracking);
  REQUIRE(c.k_theta() == 0.4);
  REQUIRE(c.theta_a() == Approx(0.2));
  s.t_s = 0.02;
  s.w_WB_B.y() = 1.0;  // pitching nose-down -> the smaller k
  c.update(s, *kin);
  REQUIRE(c.k_theta() == 0.1);
  REQUIRE(c.theta_a() == Approx(0.05));
  // Saturation is reported, not hidden.
  s.t_s = 0.03;
  s.v_WB_W.x() = 10.0;
  s.w_WB_B.y() = -1.0;
  c.update(s, *kin);
  REQUIRE(c.saturated());
  REQUIRE(c.theta_a() == Approx(p.max_amplitude_rad));
  p.k_down_rad_per_mps = 1.0;
  REQUIRE_THROWS_WITH(ForwardPitchController(p), flapfsi_test::contains("k_up >= k_down"));
}

TEST_CASE("PID altitude hold through the stroke amplitude settles on the setpoint") {
  auto kin = make_kin();
  kinematics::MassProperties body{2e-4, Vec3::Zero(), Mat3::Identity() * 1e-9};
  kinematics::MassProperties none{0.0, Vec3::Zero(), Mat3::Zero()};
  MultibodyFlyer f(body, none, none, kin, DofMask::fixed().set(DofMask::z, true), 9.81);
  // Lift at 115° would hover exactly at 0.9 of the weight: the PID must find more amplitude.
  AmplitudeLift lift(*kin, 0.9 * 2e-4 * 9.81);
  PidController::Params p;
  p.measurement = Measurement::altitude_m;
  p.actuator = Actuator::stroke_amplitude;
  p.setpoint = 0.01;
  p.kp = 20.0;
  p.ki = 20.0;
  p.kd = 2.0;
  p.output_min = deg_to_rad(60.0);
  p.output_max = deg_to_rad(170.0);
  PidController pid(p);
  BodyState s;
  const double dt = 1.0 / 70.0 / 50.0;
  for (int i = 0; i < 70 * 50 * 4; ++i) {  // 4 s
    s = rk4_step(f, &lift, s, dt);
    pid.update(s, *kin);
  }
  INFO("altitude " << s.p_WB.z() << " m, amplitude " << rad_to_deg(pid.output()) << " deg");
  REQUIRE(s.p_WB.z() == Approx(0.01).margin(2e-4));
  // Lift = weight needs Φ = 115°/sqrt(0.9).
  REQUIRE(rad_to_deg(pid.output()) == Approx(115.0 / std::sqrt(0.9)).margin(0.5));
  REQUIRE_THROWS_WITH(parse_actuator("flap_speed"), flapfsi_test::contains("stroke_amplitude"));
}
