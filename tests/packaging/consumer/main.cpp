// Uses the installed SDK: Kokkos guard, rotations, errors.
#include <flapfsi/core/core.hpp>

#include <cmath>
#include <iostream>

int main() {
  flapfsi::KokkosRuntime kokkos;
  std::cout << "flapfsi " << flapfsi::version() << " on " << flapfsi::KokkosRuntime::describe()
            << "\n";
  const flapfsi::EulerAngles theta{0.1, -0.2, 0.3};
  const flapfsi::Mat3 K = flapfsi::euler_rate_matrix(theta);
  const flapfsi::Mat3 I = K * flapfsi::euler_rate_matrix_inverse(theta);
  if ((I - flapfsi::Mat3::Identity()).norm() > 1e-12) return 1;
  try {
    flapfsi::euler_rate_matrix({0.0, flapfsi::pi / 2, 0.0});
    return 2;
  } catch (const flapfsi::NumericalError& e) {
    std::cout << "expected error: " << e.message() << "\n";
  }
  return 0;
}
