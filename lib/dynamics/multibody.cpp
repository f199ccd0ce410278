// Newton–Euler of the body and its prescribed-motion wings: one 6x6 system.
#include "flapfsi/dynamics/multibody.hpp"

#include "flapfsi/core/error.hpp"

#include <Eigen/Cholesky>

#include <cmath>
#include <sstream>

namespace flapfsi::dynamics {

using kinematics::WingSide;

// ----------------------------------------------------------------- DofMask

const char* DofMask::name(int dof) {
  static const char* names[6] = {"x", "y", "z", "roll", "pitch", "yaw"};
  return names[dof];
}

DofMask DofMask::free6() {
  DofMask m;
  m.free_.fill(true);
  return m;
}
DofMask DofMask::longitudinal() {
  DofMask m;
  m.set(x, true).set(z, true).set(pitch, true);
  return m;
}
DofMask DofMask::fixed() { return DofMask(); }

DofMask& DofMask::set(int dof, bool free) {
  FLAPFSI_CHECK(dof >= 0 && dof < 6, ConfigError, "DOF index must be 0..5, got {}", dof);
  free_[static_cast<std::size_t>(dof)] = free;
  return *this;
}

int DofMask::count_free() const {
  int n = 0;
  for (bool f : free_) n += f ? 1 : 0;
  return n;
}

std::string DofMask::describe() const {
  std::string s;
  for (int i = 0; i < 6; ++i) {
    if (!is_free(i)) continue;
    if (!s.empty()) s += ",";
    s += name(i);
  }
  return s.empty() ? "fixed" : s;
}

DofMask DofMask::parse(const std::string& spec) {
  if (spec == "free" || spec == "free6") return free6();
  if (spec == "longitudinal") return longitudinal();
  if (spec == "fixed" || spec == "tethered") return fixed();
  DofMask m;
  std::stringstream ss(spec);
  std::string item;
  while (std::getline(ss, item, ',')) {
    const auto b = item.find_first_not_of(' '), e = item.find_last_not_of(' ');
    item = b == std::string::npos ? "" : item.substr(b, e - b + 1);
    int found = -1;
    for (int i = 0; i < 6; ++i) {
      if (item == name(i)) found = i;
    }
    FLAPFSI_CHECK(found >= 0, ConfigError,
                  "unknown degree of freedom '{}' in '{}'; expected a comma-separated list of x, "
                  "y, z, roll, pitch, yaw, or one of free, longitudinal, fixed",
                  item, spec);
    m.set(found, true);
  }
  return m;
}

// ----------------------------------------------------------------- BodyState

double BodyState::nose_up_angle() const {
  const Vec3 nose_W = R_WB() * Vec3::UnitX();
  return std::atan2(nose_W.z(), std::hypot(nose_W.x(), nose_W.y()));
}

// ----------------------------------------------------------------- flyer

// Motion of one part relative to the body, in body axes, about the body CoM.
struct MultibodyFlyer::PartMotion {
  double m = 0.0;
  Vec3 c = Vec3::Zero();       // CoM in B
  Vec3 dc = Vec3::Zero();      // its B-frame rate
  Vec3 ddc = Vec3::Zero();     // its B-frame second derivative
  Mat3 I = Mat3::Zero();       // inertia about own CoM, B axes
  Vec3 w_rel = Vec3::Zero();   // angular velocity relative to B, B axes
  Vec3 dw_rel = Vec3::Zero();  // its B-frame derivative
  Mat3 R_BP = Mat3::Identity();
  Vec3 p_BP = Vec3::Zero();
};

MultibodyFlyer::MultibodyFlyer(const kinematics::FlyerMorphology& morph,
                               std::shared_ptr<kinematics::FlappingKinematics> kin, DofMask mask,
                               double gravity_mps2)
    : kin_(std::move(kin)), mask_(mask), g_(gravity_mps2) {
  morph.validate();
  parts_[0] = {morph.body.mass_kg, Vec3::Zero(), morph.body.inertia_com_B};
  parts_[1] = morph.wing.mass_properties();
  parts_[2] = parts_[1];
  // The right wing is the mirror image of the left (y -> -y in its own frame).
  const Mat3 M = kinematics::mirror_y();
  parts_[2].com = M * parts_[1].com;
  parts_[2].inertia_com = M * parts_[1].inertia_com * M;
  init();
}

MultibodyFlyer::MultibodyFlyer(const kinematics::MassProperties& body,
                               const kinematics::MassProperties& left_wing,
                               const kinematics::MassProperties& right_wing,
                               std::shared_ptr<kinematics::FlappingKinematics> kin, DofMask mask,
                               double gravity_mps2)
    : kin_(std::move(kin)), mask_(mask), g_(gravity_mps2) {
  FLAPFSI_CHECK(body.com.norm() == 0.0, ConfigError,
                "the body frame origin is the body's centre of mass: give body.com = 0 (got "
                "({}, {}, {}) m) and express the hinges relative to it",
                body.com.x(), body.com.y(), body.com.z());
  parts_[0] = body;
  parts_[1] = left_wing;
  parts_[2] = right_wing;
  init();
}

void MultibodyFlyer::init() {
  FLAPFSI_CHECK(kin_ != nullptr, ConfigError, "MultibodyFlyer needs wing kinematics (got null)");
  FLAPFSI_CHECK(std::isfinite(g_) && g_ >= 0.0, ConfigError,
                "gravity_mps2 must be >= 0 (magnitude, acting along -z), got {}", g_);
  kinematics::check_mass_properties(parts_[0], "body", false);
  kinematics::check_mass_properties(parts_[1], "left wing", true);
  kinematics::check_mass_properties(parts_[2], "right wing", true);
  total_mass_ = parts_[0].mass_kg + parts_[1].mass_kg + parts_[2].mass_kg;
}

void MultibodyFlyer::check_state(const BodyState& s) const {
  FLAPFSI_CHECK(s.p_WB.allFinite() && s.v_WB_W.allFinite() && s.w_WB_B.allFinite() &&
                    s.q_WB.coeffs().allFinite() && std::isfinite(s.t_s),
                NumericalError, "body state at t = {} s is not finite", s.t_s);
  for (int i = 0; i < 3; ++i) {
    FLAPFSI_CHECK(mask_.is_free(i) || s.v_WB_W[i] == 0.0, ConfigError,
                  "body velocity along {} is {} m/s but that DOF is constrained (mask {}); start "
                  "constrained DOFs at rest",
                  DofMask::name(i), s.v_WB_W[i], mask_.describe());
    FLAPFSI_CHECK(mask_.is_free(3 + i) || s.w_WB_B[i] == 0.0, ConfigError,
                  "body {} rate is {} rad/s but that DOF is constrained (mask {}); start "
                  "constrained DOFs at rest",
                  DofMask::name(3 + i), s.w_WB_B[i], mask_.describe());
  }
}

namespace {
void wing_part_motion(const kinematics::FlappingKinematics& kin, WingSide side, double t,
                      const kinematics::MassProperties& mp, Vec3& c, Vec3& dc, Vec3& ddc, Mat3& I,
                      Vec3& w_rel, Vec3& dw_rel, Mat3& R_BP, Vec3& p_BP) {
  const kinematics::WingMotion wm = kin.motion(side, t);
  const Vec3 r = wm.R_BW * mp.com;  // hinge -> wing CoM, B axes
  c = wm.p_BH + r;
  dc = wm.w_BW_B.cross(r);
  ddc = wm.dw_BW_B.cross(r) + wm.w_BW_B.cross(dc);
  I = wm.R_BW * mp.inertia_com * wm.R_BW.transpose();
  w_rel = wm.w_BW_B;
  dw_rel = wm.dw_BW_B;
  R_BP = wm.R_BW;
  p_BP = wm.p_BH;
}
}  // namespace

PartArray MultibodyFlyer::part_kinematics(const BodyState& s) const {
  const Mat3 R = s.R_WB();
  PartArray out;
  for (int i = 0; i < num_parts; ++i) {
    Vec3 c = Vec3::Zero(), dc = Vec3::Zero(), ddc = Vec3::Zero(), w_rel = Vec3::Zero(),
         dw_rel = Vec3::Zero(), p_BP = Vec3::Zero();
    Mat3 I = parts_[0].inertia_com, R_BP = Mat3::Identity();
    if (i > 0) {
      wing_part_motion(*kin_, i == 1 ? WingSide::left : WingSide::right, s.t_s, parts_[i], c, dc,
                       ddc, I, w_rel, dw_rel, R_BP, p_BP);
    }
    PartKinematics& k = out[static_cast<std::size_t>(i)];
    k.R_WP = R * R_BP;
    k.p_WP = s.p_WB + R * p_BP;
    k.com_W = s.p_WB + R * c;
    k.v_com_W = s.v_WB_W + R * (s.w_WB_B.cross(c) + dc);
    k.w_WP_W = R * (s.w_WB_B + w_rel);
    // Accelerations with the body's own acceleration taken as zero.
    const Vec3& w = s.w_WB_B;
    k.a_com_W = R * (w.cross(w.cross(c)) + 2.0 * w.cross(dc) + ddc);
    k.dw_WP_W = R * (dw_rel + w.cross(w_rel));
  }
  return out;
}

MultibodyFlyer::Evaluation MultibodyFlyer::evaluate(const BodyState& s, LoadModel* model) const {
  WrenchArray loads{};
  if (model != nullptr) loads = model->loads(s.t_s, part_kinematics(s));
  return evaluate(s, loads);
}

MultibodyFlyer::Evaluation MultibodyFlyer::evaluate(const BodyState& s,
                                                    const WrenchArray& loads) const {
  const Mat3 R = s.R_WB();
  const Mat3 Rt = R.transpose();
  const Vec3& w = s.w_WB_B;
  const Vec3 g_B = Rt * Vec3(0.0, 0.0, -g_);

  PartMotion pm[num_parts];
  pm[0].m = parts_[0].mass_kg;
  pm[0].I = parts_[0].inertia_com;
  for (int i = 1; i < num_parts; ++i) {
    pm[i].m = parts_[i].mass_kg;
    wing_part_motion(*kin_, i == 1 ? WingSide::left : WingSide::right, s.t_s, parts_[i], pm[i].c,
                     pm[i].dc, pm[i].ddc, pm[i].I, pm[i].w_rel, pm[i].dw_rel, pm[i].R_BP,
                     pm[i].p_BP);
  }

  // A x = b with x = (a_O, α) in body axes; A is the composite spatial inertia at O.
  Mat6 A = Mat6::Zero();
  Vec6 b = Vec6::Zero();
  A.topLeftCorner<3, 3>() = total_mass_ * Mat3::Identity();
  Vec3 known_acc[num_parts];  // acceleration of each CoM with a_O = α = 0
  for (int i = 0; i < num_parts; ++i) {
    const PartMotion& p = pm[i];
    const Mat3 C = skew(p.c);
    A.topRightCorner<3, 3>() -= p.m * C;
    A.bottomLeftCorner<3, 3>() += p.m * C;
    A.bottomRightCorner<3, 3>() += p.I - p.m * C * C;
    known_acc[i] = w.cross(w.cross(p.c)) + 2.0 * w.cross(p.dc) + p.ddc;
    const Vec3 w_i = w + p.w_rel;
    const Vec3 f_inertial = p.m * known_acc[i];
    const Vec3 t_inertial =
        p.c.cross(f_inertial) + p.I * (p.dw_rel + w.cross(p.w_rel)) + w_i.cross(p.I * w_i);
    // External: gravity at the CoM and the given wrench.
    const Vec3 f_ext = p.m * g_B + Rt * loads[static_cast<std::size_t>(i)].force_W;
    const Vec3 t_ext = p.c.cross(p.m * g_B) + Rt * loads[static_cast<std::size_t>(i)].torque_about(s.p_WB);
    b.head<3>() += f_ext - f_inertial;
    b.tail<3>() += t_ext - t_inertial;
  }

  // Mixed coordinates x' = (a_O in W, α in B): A' = T^T A T, b' = T^T b, T = diag(R^T, I).
  Mat6 Ap;
  Ap.topLeftCorner<3, 3>() = total_mass_ * Mat3::Identity();
  Ap.topRightCorner<3, 3>() = R * A.topRightCorner<3, 3>();
  Ap.bottomLeftCorner<3, 3>() = A.bottomLeftCorner<3, 3>() * Rt;
  Ap.bottomRightCorner<3, 3>() = A.bottomRightCorner<3, 3>();
  Vec6 bp;
  bp.head<3>() = R * b.head<3>();
  bp.tail<3>() = b.tail<3>();

  Vec6 xp = Vec6::Zero();
  const int nf = mask_.count_free();
  if (nf == 6) {
    xp = Ap.llt().solve(bp);
  } else if (nf > 0) {
    int idx[6], k = 0;
    for (int d = 0; d < 6; ++d) {
      if (mask_.is_free(d)) idx[k++] = d;
    }
    MatX Af(nf, nf);
    VecX bf(nf);
    for (int r = 0; r < nf; ++r) {
      bf(r) = bp(idx[r]);
      for (int c = 0; c < nf; ++c) Af(r, c) = Ap(idx[r], idx[c]);
    }
    const VecX xf = Af.llt().solve(bf);
    for (int r = 0; r < nf; ++r) xp(idx[r]) = xf(r);
  }
  FLAPFSI_CHECK(xp.allFinite(), NumericalError,
                "body accelerations at t = {} s are not finite (loads or state diverged)", s.t_s);

  Evaluation ev;
  ev.a_WB_W = xp.head<3>();
  ev.dw_WB_B = xp.tail<3>();
  const Vec6 reaction = Ap * xp - bp;
  ev.constraint.force_W = reaction.head<3>();
  ev.constraint.torque_W = R * reaction.tail<3>();
  ev.constraint.point_W = s.p_WB;

  const Vec3 a_O_B = Rt * ev.a_WB_W;
  const Vec3& alpha = ev.dw_WB_B;
  ev.wing_inertial.point_W = s.p_WB;
  for (int i = 0; i < num_parts; ++i) {
    const PartMotion& p = pm[i];
    const Vec3 a_i = a_O_B + alpha.cross(p.c) + known_acc[i];
    const Vec3 w_i = w + p.w_rel;
    const Vec3 alpha_i = alpha + p.dw_rel + w.cross(p.w_rel);
    PartKinematics& k = ev.parts[static_cast<std::size_t>(i)];
    k.R_WP = R * p.R_BP;
    k.p_WP = s.p_WB + R * p.p_BP;
    k.com_W = s.p_WB + R * p.c;
    k.v_com_W = s.v_WB_W + R * (w.cross(p.c) + p.dc);
    k.w_WP_W = R * w_i;
    k.a_com_W = R * a_i;
    k.dw_WP_W = R * alpha_i;
    if (i > 0) {
      const Vec3 f = p.m * a_i;
      ev.wing_inertial.force_W -= R * f;
      ev.wing_inertial.torque_W -= R * (p.c.cross(f) + p.I * alpha_i + w_i.cross(p.I * w_i));
    }
  }
  return ev;
}

MultibodyFlyer::Composite MultibodyFlyer::composite(double t_s) const {
  Composite c;
  Vec3 cc[num_parts], dcc[num_parts], w_rel[num_parts];
  Mat3 I[num_parts];
  for (int i = 0; i < num_parts; ++i) {
    cc[i] = dcc[i] = w_rel[i] = Vec3::Zero();
    I[i] = parts_[i].inertia_com;
    if (i > 0) {
      Vec3 ddc, dw_rel, p_BP;
      Mat3 R_BP;
      wing_part_motion(*kin_, i == 1 ? WingSide::left : WingSide::right, t_s, parts_[i], cc[i],
                       dcc[i], ddc, I[i], w_rel[i], dw_rel, R_BP, p_BP);
    }
    c.com_B += parts_[i].mass_kg * cc[i] / total_mass_;
    c.com_rate_B += parts_[i].mass_kg * dcc[i] / total_mass_;
  }
  for (int i = 0; i < num_parts; ++i) {
    const double m = parts_[i].mass_kg;
    const Vec3 r = cc[i] - c.com_B;
    const Mat3 S = skew(r);
    c.inertia_B += I[i] - m * S * S;
    c.h_rel_B += m * r.cross(dcc[i] - c.com_rate_B) + I[i] * w_rel[i];
  }
  return c;
}

Vec3 MultibodyFlyer::system_com_W(const BodyState& s) const {
  const PartArray k = part_kinematics(s);
  Vec3 c = Vec3::Zero();
  for (int i = 0; i < num_parts; ++i) c += parts_[i].mass_kg * k[static_cast<std::size_t>(i)].com_W;
  return c / total_mass_;
}

Vec3 MultibodyFlyer::linear_momentum_W(const BodyState& s) const {
  const PartArray k = part_kinematics(s);
  Vec3 P = Vec3::Zero();
  for (int i = 0; i < num_parts; ++i) P += parts_[i].mass_kg * k[static_cast<std::size_t>(i)].v_com_W;
  return P;
}

Vec3 MultibodyFlyer::angular_momentum_about_com_W(const BodyState& s) const {
  const PartArray k = part_kinematics(s);
  const Vec3 cm = system_com_W(s);
  Vec3 H = Vec3::Zero();
  for (int i = 0; i < num_parts; ++i) {
    const PartKinematics& p = k[static_cast<std::size_t>(i)];
    const Mat3 R_WPcom = p.R_WP;  // inertia given in the part frame
    const Mat3 I_W = R_WPcom * parts_[i].inertia_com * R_WPcom.transpose();
    H += (p.com_W - cm).cross(parts_[i].mass_kg * p.v_com_W) + I_W * p.w_WP_W;
  }
  return H;
}

double MultibodyFlyer::kinetic_energy(const BodyState& s) const {
  const PartArray k = part_kinematics(s);
  double T = 0.0;
  for (int i = 0; i < num_parts; ++i) {
    const PartKinematics& p = k[static_cast<std::size_t>(i)];
    const Mat3 I_W = p.R_WP * parts_[i].inertia_com * p.R_WP.transpose();
    T += 0.5 * parts_[i].mass_kg * p.v_com_W.squaredNorm() + 0.5 * p.w_WP_W.dot(I_W * p.w_WP_W);
  }
  return T;
}

Vec3 MultibodyFlyer::wing_point_W(WingSide side, const BodyState& s, const Vec3& p_W) const {
  return s.p_WB + s.R_WB() * kin_->point_B(side, s.t_s, p_W);
}

Vec3 MultibodyFlyer::wing_point_velocity_W(WingSide side, const BodyState& s, const Vec3& p_W) const {
  const Vec3 r_B = kin_->point_B(side, s.t_s, p_W);
  return s.v_WB_W + s.R_WB() * (s.w_WB_B.cross(r_B) + kin_->point_velocity_B(side, s.t_s, p_W));
}

}  // namespace flapfsi::dynamics
