// Benchmark of the quasi-steady model and a whole quasi-steady free flight
// (prints JSON):
//   qs_call_us                    one QuasiSteadyModel::compute (body + 2 wings)
//   ns_per_strip_evaluation       that divided by the Gauss-point evaluations (2 per strip)
//   ns_per_strip                  per strip
//   run_30beats_200steps_s        30 beats x 200 RK4 steps, longitudinal, 20 strips per wing
//   dynamics_only_30beats_200steps_s  the same run with the aero model replaced by nothing
//   aero_share                    1 - dynamics_only / run
#include <flapfsi/aero/quasi_steady.hpp>
#include <flapfsi/core/core.hpp>
#include <flapfsi/dynamics/integrators.hpp>

#include <fmt/format.h>

#include "bench_util.hpp"

#include <chrono>
#include <memory>

using namespace flapfsi;
using flapfsi::bench::best_of;

int main() {
  auto morph = kinematics::macroglossum_stellatarum();
  morph.frequency_hz = 75.0;
  kinematics::StrokeParameters sp = morph.hover_stroke;
  sp.stroke_amplitude = deg_to_rad(72.0);
  auto kin = std::make_shared<kinematics::FlappingKinematics>(morph.flapping_config(), kinematics::make_law(sp));
  dynamics::MultibodyFlyer flyer(morph, kin, dynamics::DofMask::longitudinal());
  aero::QuasiSteadyParams p;
  p.strips_per_wing = 20;
  aero::QuasiSteadyModel qs(morph, p);

  dynamics::BodyState s;
  s.q_WB = quaternion_from_euler({0.0, -morph.body_angle_hover_rad, 0.0});
  s.v_WB_W = Vec3(1.0, 0.0, 0.0);
  const dynamics::PartArray parts = flyer.part_kinematics(s);
  const int n_calls = 20000;
  double sink = 0.0;
  const double t_call = best_of(5, [&] {
    for (int i = 0; i < n_calls; ++i) {
      sink += qs.compute({1e-6 * i, &parts, false})[1].force_W.z();
    }
  });
  const double dt = 1.0 / morph.frequency_hz / 200.0;
  auto run = [&](dynamics::LoadModel* model) {
    return best_of(3, [&] {
      dynamics::BodyState st = s;
      for (int i = 0; i < 30 * 200; ++i) st = dynamics::rk4_step(flyer, model, st, dt);
      sink += st.p_WB.z();
    });
  };
  const double t_run = run(&qs);
  const double t_dyn = run(nullptr);
  const int evals = 2 * qs.evaluations_per_wing();
  fmt::print("{{\n  \"benchmark\": \"quasi_steady\",\n");
  fmt::print("  \"strips_per_wing\": {},\n  \"gauss_points_per_call\": {},\n", p.strips_per_wing, evals);
  fmt::print("  \"qs_call_us\": {:.4f},\n", 1e6 * t_call / n_calls);
  fmt::print("  \"ns_per_strip_evaluation\": {:.2f},\n", 1e9 * t_call / n_calls / evals);
  fmt::print("  \"ns_per_strip\": {:.2f},\n", 2.0 * 1e9 * t_call / n_calls / evals);
  fmt::print("  \"run_30beats_200steps_s\": {:.5f},\n", t_run);
  fmt::print("  \"dynamics_only_30beats_200steps_s\": {:.5f},\n", t_dyn);
  fmt::print("  \"aero_share\": {:.3f},\n", 1.0 - t_dyn / t_run);
  fmt::print("  \"checksum\": {:.6e}\n}}\n", sink);
  return 0;
}
