// Example: integrate a body orientation two ways — Euler angles through the
// rate matrix K(Θ) of paper eq. (3b), and quaternions — and compare them.
// Writes <out>/orientation.csv. Usage: orientation_integration [out_dir]
#include <flapfsi/core/core.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>

using namespace flapfsi;

namespace {
// A wobbling body rate, rad/s in body axes (nothing special, just smooth).
Vec3 w_WB_B(double t) { return {0.4 * std::sin(3.0 * t), 0.8 + 0.2 * std::cos(t), 0.3}; }
}  // namespace

int main(int argc, char** argv) {
  const std::filesystem::path out = argc > 1 ? argv[1] : "out/orientation";
  std::filesystem::create_directories(out);
  const double dt = 1e-3, t_end = 5.0;
  Vec3 theta = Vec3::Zero();  // (roll, pitch, yaw), rad
  Quat q = Quat::Identity();
  std::ofstream csv(out / "orientation.csv");
  csv << "t_s,roll_deg,pitch_deg,yaw_deg,angle_between_deg\n";
  auto rate = [](double t, const Vec3& th) {
    return Vec3(euler_rate_matrix(EulerAngles::from_vector(th)) * w_WB_B(t));
  };
  const int n = static_cast<int>(std::lround(t_end / dt));
  for (int i = 0; i <= n; ++i) {
    const double t = i * dt;
    const Mat3 R_euler = rotation_from_euler(EulerAngles::from_vector(theta));
    const double diff = so3_log(R_euler.transpose() * q.toRotationMatrix()).norm();
    if (i % 50 == 0) {
      csv << fmt::format("{:.3f},{:.6f},{:.6f},{:.6f},{:.3e}\n", t, rad_to_deg(theta.x()),
                         rad_to_deg(theta.y()), rad_to_deg(theta.z()), rad_to_deg(diff));
    }
    if (i == n) {
      log::info("after {} s the two orientations differ by {:.2e} deg", t, rad_to_deg(diff));
      break;
    }
    // RK4 on Θ; the quaternion uses the midpoint rate (second order).
    const Vec3 k1 = rate(t, theta), k2 = rate(t + dt / 2, theta + dt / 2 * k1),
               k3 = rate(t + dt / 2, theta + dt / 2 * k2), k4 = rate(t + dt, theta + dt * k3);
    theta += dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    q = integrate_quaternion(q, w_WB_B(t + dt / 2), dt);
  }
  log::info("wrote {}", (out / "orientation.csv").string());
  return 0;
}
