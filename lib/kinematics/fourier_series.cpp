// Fourier series in wingbeats with exact first and second derivatives.
#include "flapfsi/kinematics/fourier_series.hpp"

#include "flapfsi/core/error.hpp"
#include "flapfsi/core/units.hpp"

#include <algorithm>
#include <cmath>

namespace flapfsi::kinematics {

FourierSeries::FourierSeries(double mean, std::vector<double> cos_coeffs,
                             std::vector<double> sin_coeffs, std::string name)
    : mean_(mean), cos_(std::move(cos_coeffs)), sin_(std::move(sin_coeffs)), name_(std::move(name)) {
  FLAPFSI_CHECK(cos_.size() == sin_.size(), ConfigError,
                "{}: cosine coefficients ({} values) and sine coefficients ({} values) must have "
                "the same length, one pair per harmonic; pad the shorter list with zeros",
                name_, cos_.size(), sin_.size());
  FLAPFSI_CHECK(std::isfinite(mean_), ConfigError, "{}: mean must be finite, got {}", name_, mean_);
  for (std::size_t k = 0; k < cos_.size(); ++k) {
    FLAPFSI_CHECK(std::isfinite(cos_[k]) && std::isfinite(sin_[k]), ConfigError,
                  "{}: harmonic {} coefficients must be finite, got cos {} sin {}", name_, k + 1,
                  cos_[k], sin_[k]);
  }
}

FourierSeries FourierSeries::constant(double value, std::string name) {
  return FourierSeries(value, {}, {}, std::move(name));
}

SeriesValue FourierSeries::evaluate(double tau) const {
  SeriesValue r;
  r.value = mean_;
  for (std::size_t k = 0; k < cos_.size(); ++k) {
    const double w = two_pi * static_cast<double>(k + 1);
    const double c = std::cos(w * tau), s = std::sin(w * tau);
    r.value += cos_[k] * c + sin_[k] * s;
    r.d1 += w * (-cos_[k] * s + sin_[k] * c);
    r.d2 += -w * w * (cos_[k] * c + sin_[k] * s);
  }
  return r;
}

FourierSeries FourierSeries::padded(int order) const {
  FLAPFSI_CHECK(order >= this->order(), DimensionError,
                "{}: cannot pad a series of order {} down to order {}", name_, this->order(), order);
  std::vector<double> c = cos_, s = sin_;
  c.resize(static_cast<std::size_t>(order), 0.0);
  s.resize(static_cast<std::size_t>(order), 0.0);
  return FourierSeries(mean_, std::move(c), std::move(s), name_);
}

FourierSeries FourierSeries::combine(double a, const FourierSeries& x, double b,
                                     const FourierSeries& y) {
  const int n = std::max(x.order(), y.order());
  const FourierSeries xp = x.padded(n), yp = y.padded(n);
  std::vector<double> c(static_cast<std::size_t>(n)), s(static_cast<std::size_t>(n));
  for (std::size_t k = 0; k < c.size(); ++k) {
    c[k] = a * xp.cos_[k] + b * yp.cos_[k];
    s[k] = a * xp.sin_[k] + b * yp.sin_[k];
  }
  return FourierSeries(a * x.mean_ + b * y.mean_, std::move(c), std::move(s), x.name_);
}

}  // namespace flapfsi::kinematics
