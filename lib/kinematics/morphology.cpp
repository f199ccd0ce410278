// Planforms, mass properties and the Macroglossum stellatarum preset.
#include "flapfsi/kinematics/morphology.hpp"

#include "flapfsi/core/error.hpp"
#include "flapfsi/core/units.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>

namespace flapfsi::kinematics {

WingPlanform::WingPlanform(std::vector<double> y, std::vector<double> x_le, std::vector<double> x_te)
    : y_(std::move(y)), x_le_(std::move(x_le)), x_te_(std::move(x_te)) {
  FLAPFSI_CHECK(y_.size() >= 2, ConfigError, "a wing planform needs at least 2 spanwise stations, got {}",
                y_.size());
  for (std::size_t i = 0; i < y_.size(); ++i) {
    FLAPFSI_CHECK(std::isfinite(y_[i]) && std::isfinite(x_le_[i]) && std::isfinite(x_te_[i]),
                  ConfigError, "wing planform station {} is not finite", i);
    FLAPFSI_CHECK(x_le_[i] >= x_te_[i], ConfigError,
                  "wing planform station {} (y = {} m): leading edge x = {} m lies behind the "
                  "trailing edge x = {} m; chords must be >= 0",
                  i, y_[i], x_le_[i], x_te_[i]);
    if (i > 0) {
      FLAPFSI_CHECK(y_[i] > y_[i - 1], ConfigError,
                    "wing planform stations must increase strictly in span: y[{}] = {} m after "
                    "y[{}] = {} m",
                    i, y_[i], i - 1, y_[i - 1]);
    }
  }
  FLAPFSI_CHECK(y_.front() >= 0.0, ConfigError,
                "wing planform must lie outboard of the hinge (y >= 0), first station at y = {} m",
                y_.front());
  FLAPFSI_CHECK(area() > 0.0, ConfigError, "wing planform has zero area");
}

WingPlanform WingPlanform::from_chord_distribution(double length_m, const std::vector<double>& r_hat,
                                                   const std::vector<double>& chord_m,
                                                   double pitch_axis_fraction) {
  FLAPFSI_CHECK(std::isfinite(length_m) && length_m > 0.0, ConfigError,
                "wing length_m must be > 0, got {}", length_m);
  FLAPFSI_CHECK(r_hat.size() == chord_m.size(), ConfigError,
                "chord distribution: {} stations r_hat but {} chords; give one chord per station",
                r_hat.size(), chord_m.size());
  FLAPFSI_CHECK(r_hat.size() >= 2 && r_hat.front() == 0.0 && r_hat.back() == 1.0, ConfigError,
                "chord distribution stations r_hat must run from 0 (hinge) to 1 (tip), got {} "
                "stations from {} to {}",
                r_hat.size(), r_hat.empty() ? 0.0 : r_hat.front(), r_hat.empty() ? 0.0 : r_hat.back());
  FLAPFSI_CHECK(pitch_axis_fraction >= 0.0 && pitch_axis_fraction <= 1.0, ConfigError,
                "pitch_axis_fraction must be in [0, 1] (fraction of chord behind the leading "
                "edge), got {}",
                pitch_axis_fraction);
  std::vector<double> y(r_hat.size()), le(r_hat.size()), te(r_hat.size());
  for (std::size_t i = 0; i < r_hat.size(); ++i) {
    FLAPFSI_CHECK(chord_m[i] >= 0.0 && std::isfinite(chord_m[i]), ConfigError,
                  "chord at station {} must be >= 0 m, got {}", i, chord_m[i]);
    y[i] = r_hat[i] * length_m;
    le[i] = pitch_axis_fraction * chord_m[i];
    te[i] = le[i] - chord_m[i];
  }
  return WingPlanform(std::move(y), std::move(le), std::move(te));
}

WingPlanform WingPlanform::from_outline(const Outline2& pts) {
  const Index n = pts.rows();
  FLAPFSI_CHECK(n >= 3, ConfigError, "a wing outline needs at least 3 points, got {}", n);
  FLAPFSI_CHECK(pts.allFinite(), ConfigError, "wing outline points must be finite");
  std::vector<double> ys;
  for (Index i = 0; i < n; ++i) ys.push_back(pts(i, 1));
  std::sort(ys.begin(), ys.end());
  ys.erase(std::unique(ys.begin(), ys.end(), [](double a, double b) { return std::abs(a - b) < 1e-15; }),
           ys.end());
  std::vector<double> le, te;
  for (double y : ys) {
    std::vector<double> xs;
    for (Index i = 0; i < n; ++i) {
      const Vec2 a = pts.row(i).transpose(), b = pts.row((i + 1) % n).transpose();
      if (a.y() == y) xs.push_back(a.x());
      if ((a.y() - y) * (b.y() - y) < 0.0) {
        xs.push_back(a.x() + (y - a.y()) / (b.y() - a.y()) * (b.x() - a.x()));
      }
    }
    const bool extreme = (y == ys.front() || y == ys.back());
    FLAPFSI_CHECK(!xs.empty(), InternalError, "no outline crossing at y = {}", y);
    std::sort(xs.begin(), xs.end());
    xs.erase(std::unique(xs.begin(), xs.end()), xs.end());
    FLAPFSI_CHECK(extreme || xs.size() <= 2, ConfigError,
                  "wing outline crosses the spanwise line y = {} m {} times; each spanwise line "
                  "must cut the outline at most twice (leading and trailing edge)",
                  y, xs.size());
    le.push_back(xs.back());
    te.push_back(xs.front());
  }
  return WingPlanform(ys, le, te);
}

WingPlanform WingPlanform::hawkmoth_like(double length_m, double mean_chord_m, double r1_hat,
                                         int stations) {
  FLAPFSI_CHECK(mean_chord_m > 0.0 && std::isfinite(mean_chord_m), ConfigError,
                "mean_chord_m must be > 0, got {}", mean_chord_m);
  FLAPFSI_CHECK(r1_hat > 0.3 && r1_hat < 0.7, ConfigError,
                "r1_hat must lie in (0.3, 0.7) for Ellington's beta-function planform, got {}", r1_hat);
  FLAPFSI_CHECK(stations >= 5, ConfigError, "stations must be >= 5, got {}", stations);
  // Ellington (1984), J. exp. Biol / Phil. Trans. R. Soc. B 305: r̂2 = 0.929 r̂1^0.732,
  // c(r̂) ∝ r̂^(p-1) (1-r̂)^(q-1) with p, q from r̂1 and r̂2.
  const double r2 = 0.929 * std::pow(r1_hat, 0.732);
  const double nu2 = r2 * r2 - r1_hat * r1_hat;
  const double k = r1_hat * (1.0 - r1_hat) / nu2 - 1.0;
  const double p = r1_hat * k, q = (1.0 - r1_hat) * k;
  std::vector<double> r(static_cast<std::size_t>(stations)), c(r.size());
  for (std::size_t i = 0; i < r.size(); ++i) {
    r[i] = static_cast<double>(i) / static_cast<double>(stations - 1);
    c[i] = std::pow(r[i], p - 1.0) * std::pow(1.0 - r[i], q - 1.0);
  }
  c.front() = 0.0;  // r̂^(p-1) -> 0 at the root for p > 1, and (1-r̂)^(q-1) -> 0 at the tip
  c.back() = 0.0;
  WingPlanform raw = from_chord_distribution(length_m, r, c, 0.25);
  const double scale = mean_chord_m / raw.mean_chord();
  for (double& ci : c) ci *= scale;
  return from_chord_distribution(length_m, r, c, 0.25);
}

double WingPlanform::moment(int a, int b) const {
  FLAPFSI_CHECK(a >= 0 && a <= 3 && b >= 0 && b <= 3, DimensionError,
                "planform moment orders must be in 0..3, got ({}, {})", a, b);
  // Integrand y^b (x_le^(a+1) - x_te^(a+1))/(a+1) has degree <= 7 per segment:
  // 4-point Gauss-Legendre is exact.
  static const double gx[4] = {-0.8611363115940526, -0.3399810435848563, 0.3399810435848563,
                               0.8611363115940526};
  static const double gw[4] = {0.3478548451374538, 0.6521451548625461, 0.6521451548625461,
                               0.3478548451374538};
  double sum = 0.0;
  for (std::size_t i = 0; i + 1 < y_.size(); ++i) {
    const double h = y_[i + 1] - y_[i];
    for (int g = 0; g < 4; ++g) {
      const double s = 0.5 * (gx[g] + 1.0);
      const double y = y_[i] + s * h;
      const double le = x_le_[i] + s * (x_le_[i + 1] - x_le_[i]);
      const double te = x_te_[i] + s * (x_te_[i + 1] - x_te_[i]);
      sum += 0.5 * h * gw[g] * std::pow(y, b) * (std::pow(le, a + 1) - std::pow(te, a + 1)) / (a + 1);
    }
  }
  return sum;
}

double WingPlanform::area() const { return moment(0, 0); }

double WingPlanform::radius_hat(int k) const {
  FLAPFSI_CHECK(k >= 1 && k <= 3, ConfigError, "radius_hat order must be 1, 2 or 3, got {}", k);
  return std::pow(moment(0, k) / (area() * std::pow(length(), k)), 1.0 / k);
}

namespace {
double interp(const std::vector<double>& y, const std::vector<double>& v, double yq) {
  if (yq <= y.front()) return v.front();
  if (yq >= y.back()) return v.back();
  const auto it = std::upper_bound(y.begin(), y.end(), yq);
  const std::size_t i = static_cast<std::size_t>(it - y.begin()) - 1;
  const double s = (yq - y[i]) / (y[i + 1] - y[i]);
  return v[i] + s * (v[i + 1] - v[i]);
}
}  // namespace

double WingPlanform::x_le_at(double y) const { return interp(y_, x_le_, y); }
double WingPlanform::x_te_at(double y) const { return interp(y_, x_te_, y); }
double WingPlanform::chord_at(double y) const { return x_le_at(y) - x_te_at(y); }

Outline2 WingPlanform::outline() const {
  // Counter-clockwise seen from +z: out along the trailing edge (x_te, y
  // increasing) and back along the leading edge.
  std::vector<Vec2> pts;
  const double tiny = 1e-12 * length();
  for (std::size_t i = 0; i < y_.size(); ++i) pts.emplace_back(x_te_[i], y_[i]);
  for (std::size_t j = y_.size(); j-- > 0;) {
    if (x_le_[j] - x_te_[j] > tiny) pts.emplace_back(x_le_[j], y_[j]);
  }
  Outline2 out(static_cast<Index>(pts.size()), 2);
  for (std::size_t i = 0; i < pts.size(); ++i) out.row(static_cast<Index>(i)) = pts[i].transpose();
  return out;
}

MassProperties plate_mass_properties(const WingPlanform& pf, double mass_kg) {
  FLAPFSI_CHECK(std::isfinite(mass_kg) && mass_kg >= 0.0, ConfigError,
                "wing mass_kg must be >= 0, got {}", mass_kg);
  MassProperties m;
  m.mass_kg = mass_kg;
  const double S = pf.area();
  const double sigma = mass_kg / S;  // areal density, kg/m²
  m.com = Vec3(pf.moment(1, 0) / S, pf.moment(0, 1) / S, 0.0);
  Mat3 I_O;
  const double m20 = pf.moment(2, 0), m02 = pf.moment(0, 2), m11 = pf.moment(1, 1);
  I_O << sigma * m02, -sigma * m11, 0.0,  //
      -sigma * m11, sigma * m20, 0.0,     //
      0.0, 0.0, sigma * (m20 + m02);
  m.inertia_com = I_O - mass_kg * (m.com.squaredNorm() * Mat3::Identity() - m.com * m.com.transpose());
  return m;
}

MassProperties ellipsoid_mass_properties(double mass_kg, const Vec3& ax) {
  FLAPFSI_CHECK(std::isfinite(mass_kg) && mass_kg > 0.0, ConfigError,
                "body mass_kg must be > 0, got {}", mass_kg);
  FLAPFSI_CHECK(ax.allFinite() && (ax.array() > 0.0).all(), ConfigError,
                "ellipsoid semi-axes must be > 0 m, got ({}, {}, {})", ax.x(), ax.y(), ax.z());
  MassProperties m;
  m.mass_kg = mass_kg;
  const Vec3 s = ax.cwiseAbs2();
  m.inertia_com = (mass_kg / 5.0 * Vec3(s.y() + s.z(), s.x() + s.z(), s.x() + s.y())).asDiagonal();
  return m;
}

void check_mass_properties(const MassProperties& m, const std::string& what, bool allow_zero_mass) {
  FLAPFSI_CHECK(std::isfinite(m.mass_kg) && (m.mass_kg > 0.0 || (allow_zero_mass && m.mass_kg == 0.0)),
                ConfigError, "{}: mass must be {} kg, got {}", what,
                allow_zero_mass ? ">= 0" : "> 0", m.mass_kg);
  FLAPFSI_CHECK(m.com.allFinite() && m.inertia_com.allFinite(), ConfigError,
                "{}: centre of mass and inertia must be finite", what);
  if (m.mass_kg == 0.0) {
    FLAPFSI_CHECK(m.inertia_com.norm() == 0.0, ConfigError,
                  "{}: a massless part must have zero inertia", what);
    return;
  }
  const Mat3& I = m.inertia_com;
  const double scale = I.norm();
  const double asym = (I - I.transpose()).norm();
  FLAPFSI_CHECK(asym <= 1e-12 * scale, ConfigError,
                "{}: inertia tensor must be symmetric, |I - I^T| = {:.3e} kg m² (|I| = {:.3e}); "
                "give a symmetric tensor about the centre of mass",
                what, asym, scale);
  const Vec3 ev = Eigen::SelfAdjointEigenSolver<Mat3>(0.5 * (I + I.transpose())).eigenvalues();
  FLAPFSI_CHECK(ev.minCoeff() > 0.0, ConfigError,
                "{}: inertia tensor must be positive definite, smallest principal moment is {:.3e} "
                "kg m²",
                what, ev.minCoeff());
  // Physically realisable: each principal moment at most the sum of the other two.
  FLAPFSI_CHECK(ev(2) <= (ev(0) + ev(1)) * (1.0 + 1e-9), ConfigError,
                "{}: principal moments ({:.3e}, {:.3e}, {:.3e}) kg m² violate the triangle "
                "inequality; no mass distribution has this inertia",
                what, ev(0), ev(1), ev(2));
}

FlyerMorphology FlyerMorphology::with_wing_mass_ratio(double ratio) const {
  FLAPFSI_CHECK(std::isfinite(ratio) && ratio >= 0.0 && ratio < 1.0, ConfigError,
                "flyer.wing_mass_ratio (mass of both wings over total mass) must be in [0, 1), got {}",
                ratio);
  FlyerMorphology f = *this;
  const double M = total_mass();
  f.wing.mass_kg = 0.5 * ratio * M;
  const double body_mass = M - 2.0 * f.wing.mass_kg;
  f.body.inertia_com_B *= body_mass / body.mass_kg;  // same shape and density distribution
  f.body.mass_kg = body_mass;
  return f;
}

FlappingConfig FlyerMorphology::flapping_config() const {
  FlappingConfig c;
  c.frequency_hz = frequency_hz;
  c.stroke_plane_angle_rad = stroke_plane_angle_rad;
  c.p_BH_left = p_BH_left;
  return c;
}

void FlyerMorphology::validate() const {
  check_mass_properties({body.mass_kg, Vec3::Zero(), body.inertia_com_B}, name + " body", false);
  check_mass_properties(wing.mass_properties(), name + " wing", true);
  FLAPFSI_CHECK(frequency_hz > 0.0 && std::isfinite(frequency_hz), ConfigError,
                "{}: frequency_hz must be > 0, got {}", name, frequency_hz);
}

WingPlanform WingPlanform::rectangle(double length_m, double chord_m, double pitch_axis_fraction) {
  return from_chord_distribution(length_m, {0.0, 1.0}, {chord_m, chord_m}, pitch_axis_fraction);
}

FlyerMorphology macroglossum_stellatarum() {
  // From the reference paper (§2.1): L = 20.2 mm, M = 0.21 g, wings 4.66 % of
  // M, f ≈ 70 Hz, Φ ≈ 115°, ψ = π/2 − π/4 sin 2πt.
  const double L = 20.2e-3, M = 0.21e-3, wing_ratio = 0.0466, f_hz = 70.0;
  // Mean chord (not in the paper): from its Re ≈ 3000 with U_ref = 2ΦfL
  // (DESIGN.md §6) and air ν = 1.5e-5 m²/s: c̄ = Re ν / U_ref = 7.93 mm,
  // i.e. L/c̄ = 2.55, close to Manduca sexta's 2.6 (Ellington 1984).
  const double U_ref = 2.0 * deg_to_rad(115.0) * f_hz * L;
  const double c_mean = 3000.0 * 1.5e-5 / U_ref;
  // Planform (not in the paper): Ellington's beta-function shape with
  // r̂1 = 0.45, a value typical of hawkmoths (assumed). Wing thickness is
  // for surface meshes only (assumed 1 % of L).
  WingMorphology wing(WingPlanform::hawkmoth_like(L, c_mean, 0.45), 0.5 * wing_ratio * M, 0.01 * L);
  // Body (not in the paper): ellipsoid 20 mm long (about the wing length)
  // and 7 mm thick, homogeneous — an assumption for the inertia.
  BodyMorphology body;
  body.mass_kg = M - 2.0 * wing.mass_kg;
  body.semi_axes_m = Vec3(10.0e-3, 3.5e-3, 3.5e-3);
  body.inertia_com_B = ellipsoid_mass_properties(body.mass_kg, body.semi_axes_m).inertia_com;
  FlyerMorphology f("macroglossum_stellatarum", body, wing);
  f.frequency_hz = f_hz;
  // Hinge (not in the paper): on the thorax, 3 mm ahead of the CoM, 3 mm to
  // the side and 2 mm dorsal (assumed from the body proportions).
  f.p_BH_left = Vec3(3.0e-3, 3.0e-3, 2.0e-3);
  // Hovering hawkmoths hold the body about 40° nose-up with a near-horizontal
  // stroke plane (assumed typical value): β = χ gives a horizontal stroke plane.
  f.body_angle_hover_rad = deg_to_rad(40.0);
  f.stroke_plane_angle_rad = f.body_angle_hover_rad;
  f.hover_stroke.stroke_amplitude = deg_to_rad(115.0);
  f.hover_stroke.path = PathShape::planar;
  f.validate();
  return f;
}

}  // namespace flapfsi::kinematics

namespace flapfsi::kinematics {

TriangleMesh body_surface_mesh(const FlyerMorphology& f, int n_lat, int n_lon) {
  return make_ellipsoid_mesh(f.body.semi_axes_m.x(), f.body.semi_axes_m.y(), f.body.semi_axes_m.z(),
                             n_lat, n_lon);
}

TriangleMesh wing_surface_mesh(const FlyerMorphology& f, WingSide side) {
  const TriangleMesh left = make_thin_plate_mesh(f.wing.planform.outline(), f.wing.thickness_m);
  return side == WingSide::left ? left : mirrored_y(left);
}

}  // namespace flapfsi::kinematics
