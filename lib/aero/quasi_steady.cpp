// Quasi-steady blade-element model: strips of each wing, 2-point Gauss each.
#include "flapfsi/aero/quasi_steady.hpp"

#include "flapfsi/core/error.hpp"
#include "flapfsi/core/units.hpp"

#include <algorithm>
#include <cmath>

namespace flapfsi::aero {

using dynamics::PartKinematics;
using dynamics::Wrench;
using dynamics::WrenchArray;
using kinematics::WingSide;

CoefficientModel parse_coefficient_model(const std::string& name) {
  if (name == "dickinson1999") return CoefficientModel::dickinson1999;
  if (name == "wang2004") return CoefficientModel::wang2004;
  FLAPFSI_THROW(ConfigError, "unknown force-coefficient model '{}'; expected dickinson1999 or wang2004",
                name);
}

std::string to_string(CoefficientModel m) {
  return m == CoefficientModel::dickinson1999 ? "dickinson1999" : "wang2004";
}

ForceCoefficients force_coefficients(CoefficientModel model, double alpha) {
  ForceCoefficients c;
  if (model == CoefficientModel::wang2004) {
    // Wang (2004): π-periodic in α, odd lift — valid at every angle as it stands.
    c.lift = 1.2 * std::sin(2.0 * alpha);
    c.drag = 1.4 - std::cos(2.0 * alpha);
    return c;
  }
  // Dickinson, Lehmann & Sane (1999), fitted on 0–90°: use the acute angle
  // between wind and chord, with lift changing sign with sin 2α.
  const double a = std::abs(alpha);
  const double acute = std::min(a, pi - a);
  const double deg = rad_to_deg(acute);
  const double lift = 0.225 + 1.58 * std::sin(deg_to_rad(2.13 * deg - 7.20));
  c.drag = 1.92 - 1.55 * std::cos(deg_to_rad(2.04 * deg - 9.82));
  const double s = std::sin(2.0 * alpha);
  c.lift = s > 0.0 ? lift : (s < 0.0 ? -lift : 0.0);
  return c;
}

QuasiSteadyModel::QuasiSteadyModel(const kinematics::FlyerMorphology& flyer,
                                   const QuasiSteadyParams& p)
    : p_(p), body_semi_axes_(flyer.body.semi_axes_m) {
  FLAPFSI_CHECK(std::isfinite(p.air_density_kgpm3) && p.air_density_kgpm3 > 0.0, ConfigError,
                "aero.air_density_kgpm3 must be > 0, got {}", p.air_density_kgpm3);
  FLAPFSI_CHECK(p.strips_per_wing >= 1 && p.strips_per_wing <= 10000, ConfigError,
                "aero.strips_per_wing must be in 1..10000, got {}", p.strips_per_wing);
  FLAPFSI_CHECK(std::isnan(p.rotational_coefficient) || std::isfinite(p.rotational_coefficient),
                ConfigError, "aero.rotational_coefficient must be finite (or unset), got {}",
                p.rotational_coefficient);
  FLAPFSI_CHECK(std::isfinite(p.body_drag_coefficient) && p.body_drag_coefficient >= 0.0,
                ConfigError, "aero.body_drag_coefficient must be >= 0, got {}",
                p.body_drag_coefficient);
  FLAPFSI_CHECK(p.wind_W.allFinite(), ConfigError, "aero wind velocity must be finite");
  const kinematics::WingPlanform& pf = flyer.wing.planform;
  const double y0 = pf.stations().front(), y1 = pf.length();
  const double h = (y1 - y0) / p.strips_per_wing;
  const double g = 0.5 / std::sqrt(3.0);
  for (int i = 0; i < p.strips_per_wing; ++i) {
    const double mid = y0 + (i + 0.5) * h;
    for (double y : {mid - g * h, mid + g * h}) {
      stations_.push_back({y, pf.chord_at(y), pf.x_le_at(y), 0.5 * h});
    }
  }
}

Wrench QuasiSteadyModel::wing_wrench(WingSide side, const PartKinematics& w) const {
  const double rho = p_.air_density_kgpm3;
  const Vec3 ex = w.R_WP.col(0), ey = w.R_WP.col(1), ez = w.R_WP.col(2);
  const double tip_sign = side == WingSide::left ? 1.0 : -1.0;  // right wing: tip at local −y
  Wrench out;
  out.point_W = w.p_WP;
  for (const Station& st : stations_) {
    if (st.chord_m <= 0.0) continue;
    const double c = st.chord_m;
    const Vec3 r_axis = tip_sign * st.y_m * ey;  // hinge -> twist-axis point of the strip
    const Vec3 p_axis = w.p_WP + r_axis;
    const Vec3 u = p_.wind_W - w.velocity_of(p_axis);  // air relative to the strip
    const Vec3 u_sec = u - u.dot(ey) * ey;               // in the section plane
    const double U = u_sec.norm();
    const double ux = u_sec.dot(ex), uz = u_sec.dot(ez);
    Vec3 f = Vec3::Zero();
    Vec3 r_cp = r_axis;  // no translational force acts when U = 0
    if (U > 0.0) {
      const double alpha = std::atan2(uz, -ux);
      const ForceCoefficients cf = force_coefficients(p_.coefficients, alpha);
      const Vec3 eu = u_sec / U;
      const Vec3 e_lift = ey.cross(eu);
      f += 0.5 * rho * c * U * U * (cf.lift * e_lift + cf.drag * eu);
      // Aerodynamic leading edge: blend from the geometric LE (moving LE
      // first, ux = −U) to the TE (moving TE first) so nothing jumps.
      const double s = 0.5 * (1.0 + ux / U);
      const double x_te = st.x_le_m - c;
      const double acute = std::min(std::abs(alpha), pi - std::abs(alpha));
      const double x_cp_hat = 0.05 + 0.82 * acute / pi;  // Dickinson et al. 1999
      const double x_cp = (1.0 - s) * (st.x_le_m - x_cp_hat * c) + s * (x_te + x_cp_hat * c);
      r_cp = r_axis + x_cp * ex;
      if (p_.rotational_force) {
        const double x_hat0_le = st.x_le_m / c;  // twist axis behind the geometric LE
        const double x_hat0 = (1.0 - s) * x_hat0_le + s * (1.0 - x_hat0_le);
        const double c_rot =
            std::isnan(p_.rotational_coefficient) ? pi * (0.75 - x_hat0) : p_.rotational_coefficient;
        f += -rho * c_rot * c * c * w.w_WP_W.dot(ey) * ey.cross(u_sec);
      }
    }
    Vec3 torque = r_cp.cross(f);
    if (p_.added_mass) {
      // Flat plate: added mass ρ π c²/4 per unit span, normal acceleration at mid-chord.
      const Vec3 r_mid = r_axis + (st.x_le_m - 0.5 * c) * ex;
      const Vec3 d = w.p_WP + r_mid - w.com_W;
      const Vec3 a = w.a_com_W + w.dw_WP_W.cross(d) + w.w_WP_W.cross(w.w_WP_W.cross(d));
      const Vec3 f_am = -rho * pi * c * c / 4.0 * a.dot(ez) * ez;
      f += f_am;
      torque += r_mid.cross(f_am);
    }
    out.force_W += st.weight_m * f;
    out.torque_W += st.weight_m * torque;
  }
  return out;
}

WrenchArray QuasiSteadyModel::compute(const AeroInput& in) {
  FLAPFSI_CHECK(in.parts != nullptr, InternalError, "AeroInput without part kinematics");
  const dynamics::PartArray& parts = *in.parts;
  WrenchArray out{};
  // Body drag on the ellipsoid's area projected along the relative wind.
  const PartKinematics& b = parts[0];
  const Vec3 u = p_.wind_W - b.v_com_W;
  const double U = u.norm();
  out[0].point_W = b.com_W;
  if (U > 0.0 && p_.body_drag_coefficient > 0.0) {
    const Vec3 d = b.R_WP.transpose() * (u / U);
    const Vec3& ax = body_semi_axes_;
    const double area = pi * std::sqrt(std::pow(ax.y() * ax.z() * d.x(), 2) +
                                       std::pow(ax.x() * ax.z() * d.y(), 2) +
                                       std::pow(ax.x() * ax.y() * d.z(), 2));
    out[0].force_W = 0.5 * p_.air_density_kgpm3 * p_.body_drag_coefficient * area * U * u;
  }
  out[1] = wing_wrench(WingSide::left, parts[1]);
  out[2] = wing_wrench(WingSide::right, parts[2]);
  return out;
}

}  // namespace flapfsi::aero
