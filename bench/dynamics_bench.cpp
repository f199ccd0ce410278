// Benchmark of flapfsi::dynamics (prints JSON):
//   dynamics_evaluation_us     one MultibodyFlyer::evaluate (6x6 solve, two wings)
//   eigen_6x6_llt_us           baseline in the same run: an Eigen 6x6 LLT solve
//   evaluation_over_llt        ratio of the two
//   rk4_30beats_200steps_s     30 wingbeats x 200 RK4 steps, free flight, trivial aero
//   rk4_longitudinal_30beats_200steps_s  the same with the longitudinal DOF mask
#include <flapfsi/dynamics/integrators.hpp>
#include <flapfsi/dynamics/multibody.hpp>
#include <flapfsi/kinematics/morphology.hpp>

#include <fmt/format.h>

#include "bench_util.hpp"

#include <chrono>
#include <memory>

using namespace flapfsi;
using namespace flapfsi::dynamics;
using flapfsi::bench::best_of;

namespace {
// Trivial aerodynamics: a constant lift equal to the weight on the body.
class ConstantLift : public LoadModel {
 public:
  explicit ConstantLift(double weight) : weight_(weight) {}
  WrenchArray loads(double, const PartArray& parts) override {
    WrenchArray w{};
    w[0].force_W = Vec3(0.0, 0.0, weight_);
    w[0].point_W = parts[0].com_W;
    return w;
  }

 private:
  double weight_;
};

}  // namespace

int main() {
  const auto morph = kinematics::macroglossum_stellatarum();
  kinematics::StrokeParameters sp = morph.hover_stroke;
  sp.path = kinematics::PathShape::oval;
  sp.elevation_amplitude = deg_to_rad(10.0);
  auto kin = std::make_shared<kinematics::FlappingKinematics>(morph.flapping_config(), kinematics::make_law(sp));
  MultibodyFlyer free(morph, kin, DofMask::free6());
  MultibodyFlyer lon(morph, kin, DofMask::longitudinal());
  ConstantLift lift(morph.total_mass() * standard_gravity_mps2);

  BodyState s;
  s.q_WB = quaternion_from_euler({0.0, -morph.body_angle_hover_rad, 0.0});
  const int n_eval = 200000;
  double sink = 0.0;
  const double t_eval = best_of(5, [&] {
    for (int i = 0; i < n_eval; ++i) {
      s.t_s = 1e-7 * i;
      sink += free.evaluate(s, WrenchArray{}).a_WB_W.z();
    }
  });
  Mat6 A = Mat6::Random();
  A = A * A.transpose() + Mat6::Identity();
  Vec6 b = Vec6::Random();
  const double t_llt = best_of(5, [&] {
    for (int i = 0; i < n_eval; ++i) {
      b(0) += 1e-9;
      sink += A.llt().solve(b)(0);
    }
  });
  const double dt = 1.0 / morph.frequency_hz / 200.0;
  auto run = [&](const MultibodyFlyer& f) {
    return best_of(3, [&] {
      BodyState st;
      st.q_WB = quaternion_from_euler({0.0, -morph.body_angle_hover_rad, 0.0});
      for (int i = 0; i < 30 * 200; ++i) st = rk4_step(f, &lift, st, dt);
      sink += st.p_WB.z();
    });
  };
  const double t_rk4 = run(free);
  const double t_rk4_lon = run(lon);
  fmt::print("{{\n");
  fmt::print("  \"benchmark\": \"dynamics\",\n");
  fmt::print("  \"dynamics_evaluation_us\": {:.4f},\n", 1e6 * t_eval / n_eval);
  fmt::print("  \"eigen_6x6_llt_us\": {:.4f},\n", 1e6 * t_llt / n_eval);
  fmt::print("  \"evaluation_over_llt\": {:.2f},\n", t_eval / t_llt);
  fmt::print("  \"rk4_30beats_200steps_s\": {:.5f},\n", t_rk4);
  fmt::print("  \"rk4_longitudinal_30beats_200steps_s\": {:.5f},\n", t_rk4_lon);
  fmt::print("  \"checksum\": {:.6e}\n", sink);
  fmt::print("}}\n");
  return 0;
}
