// Fourier series in nondimensional time (wingbeats), the building block of
// every wing angle law: f(τ) = mean + Σ_k a_k cos(2πkτ) + b_k sin(2πkτ).
#pragma once

#include <string>
#include <vector>

namespace flapfsi::kinematics {

/// Value and derivatives with respect to τ (wingbeats): d/dτ, d²/dτ².
struct SeriesValue {
  double value = 0.0;
  double d1 = 0.0;
  double d2 = 0.0;
};

class FourierSeries {
 public:
  /// The zero series.
  FourierSeries() = default;
  /// mean + Σ_{k=1..n} cos_coeffs[k-1] cos(2πkτ) + sin_coeffs[k-1] sin(2πkτ).
  /// `name` appears in error messages (e.g. "left.elevation").
  /// Throws ConfigError when the two arrays differ in length or hold
  /// non-finite values.
  FourierSeries(double mean, std::vector<double> cos_coeffs, std::vector<double> sin_coeffs,
                std::string name = "fourier series");

  static FourierSeries constant(double value, std::string name = "fourier series");

  SeriesValue evaluate(double tau) const;
  double value(double tau) const { return evaluate(tau).value; }

  int order() const { return static_cast<int>(cos_.size()); }
  double mean() const { return mean_; }
  const std::vector<double>& cos_coeffs() const { return cos_; }
  const std::vector<double>& sin_coeffs() const { return sin_; }
  const std::string& name() const { return name_; }

  /// Same harmonics padded with zeros to `order` (for blending two series).
  FourierSeries padded(int order) const;
  /// a*this + b*other, harmonic by harmonic (orders may differ).
  static FourierSeries combine(double a, const FourierSeries& x, double b, const FourierSeries& y);

 private:
  double mean_ = 0.0;
  std::vector<double> cos_;
  std::vector<double> sin_;
  std::string name_ = "fourier series";
};

}  // namespace flapfsi::kinematics
