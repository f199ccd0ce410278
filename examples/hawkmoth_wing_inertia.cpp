// Example: how much the hawkmoth's wing mass alone turns its body.
//
// The model Macroglossum stellatarum of the reference paper flaps in vacuum
// (no aerodynamics, no gravity) with the oval tip path θ = θa sin 2πτ that
// the paper uses to pitch down (eq. 7, θa = 10°), longitudinal DOFs only.
// With real wing mass the body pitches nose-down by inertia alone (paper §3:
// "orientation adjustment by wing inertia"); with massless wings it cannot
// move at all. Writes history.csv and wingtips.csv into each output folder.
//
// Usage: hawkmoth_wing_inertia [out_dir] [wing_mass_ratio] [beats]
#include <flapfsi/core/core.hpp>
#include <flapfsi/dynamics/integrators.hpp>
#include <flapfsi/dynamics/multibody.hpp>
#include <flapfsi/kinematics/morphology.hpp>

#include <fmt/format.h>
#include <fmt/os.h>

#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>

using namespace flapfsi;
using namespace flapfsi::dynamics;
using kinematics::WingSide;

int main(int argc, char** argv) {
  try {
    const std::filesystem::path out = argc > 1 ? argv[1] : "out/wing_inertia";
    const double ratio = argc > 2 ? std::stod(argv[2]) : 0.0466;
    const int beats = argc > 3 ? std::stoi(argv[3]) : 10;
    FLAPFSI_CHECK(beats > 0, ConfigError, "beats must be > 0, got {}", beats);
    const auto morph = kinematics::macroglossum_stellatarum().with_wing_mass_ratio(ratio);

    kinematics::StrokeParameters sp = morph.hover_stroke;
    sp.path = kinematics::PathShape::oval;
    sp.elevation_amplitude = deg_to_rad(10.0);
    auto kin = std::make_shared<kinematics::FlappingKinematics>(morph.flapping_config(),
                                                                kinematics::make_law(sp));
    MultibodyFlyer flyer(morph, kin, DofMask::longitudinal(), /*gravity_mps2=*/0.0);

    BodyState s;
    s.q_WB = quaternion_from_euler({0.0, -morph.body_angle_hover_rad, 0.0});
    std::filesystem::create_directories(out);
    auto hist = fmt::output_file((out / "history.csv").string());
    hist.print(
        "t_beats,t_s,x_m,z_m,pitch_deg,u_mps,w_mps,pitch_rate_degps,com_x_m,com_z_m,"
        "hinge_Fx_N,hinge_Fz_N,hinge_My_Nm,theta_a_deg\n");
    auto tips = fmt::output_file((out / "wingtips.csv").string());
    tips.print(
        "t_beats,left_x_B_m,left_y_B_m,left_z_B_m,left_x_W_m,left_y_W_m,left_z_W_m,"
        "right_x_B_m,right_y_B_m,right_z_B_m,right_x_W_m,right_y_W_m,right_z_W_m\n");
    const Vec3 tip_W(0.0, morph.wing.planform.length(), 0.0);
    const int steps_per_beat = 200;
    const double dt = 1.0 / morph.frequency_hz / steps_per_beat;
    for (int i = 0; i <= beats * steps_per_beat; ++i) {
      if (i % 4 == 0) {
        const auto ev = flyer.evaluate(s, WrenchArray{});
        const Vec3 cm = flyer.system_com_W(s);
        hist.print("{:.5f},{:.7e},{:.7e},{:.7e},{:.6f},{:.7e},{:.7e},{:.6f},{:.7e},{:.7e},{:.6e},{:.6e},{:.6e},{:.3f}\n",
                   s.t_s * morph.frequency_hz, s.t_s, s.p_WB.x(), s.p_WB.z(),
                   rad_to_deg(s.nose_up_angle()), s.v_WB_W.x(), s.v_WB_W.z(),
                   rad_to_deg(-s.w_WB_B.y()), cm.x(), cm.z(), ev.wing_inertial.force_W.x(),
                   ev.wing_inertial.force_W.z(), ev.wing_inertial.torque_W.y(), 10.0);
        tips.print("{:.5f}", s.t_s * morph.frequency_hz);
        for (WingSide side : {WingSide::left, WingSide::right}) {
          const Vec3 pW = side == WingSide::left ? tip_W : Vec3(kinematics::mirror_y() * tip_W);
          const Vec3 b = kin->point_B(side, s.t_s, pW), w = flyer.wing_point_W(side, s, pW);
          tips.print(",{:.7e},{:.7e},{:.7e},{:.7e},{:.7e},{:.7e}", b.x(), b.y(), b.z(), w.x(), w.y(), w.z());
        }
        tips.print("\n");
      }
      if (i < beats * steps_per_beat) s = rk4_step(flyer, nullptr, s, dt);
    }
    const double pitch_change = rad_to_deg(s.nose_up_angle()) - rad_to_deg(morph.body_angle_hover_rad);
    log::info("wing mass ratio {:.4f}: body angle changed by {:+.3f} deg in {} beats (negative = "
              "nose down); results in {}",
              ratio, pitch_change, beats, out.string());
    return 0;
  } catch (const std::exception& e) {
    fmt::print(stderr, "hawkmoth_wing_inertia: {}\n", e.what());
    return 2;
  }
}
