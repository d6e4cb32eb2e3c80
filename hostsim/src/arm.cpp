// hostsim arm: URDF -> ODE bodies and hinges (see arm.hpp for the model choices).
#include "hostsim/arm.hpp"

#include <cmath>
#include <functional>
#include <mutex>

#include <ode/ode.h>
#include <urdf_parser/urdf_parser.h>

#include "hostsim/rng.hpp"

namespace hostsim {

namespace {

constexpr double kPi = 3.14159265358979323846;

Eigen::Isometry3d to_iso(const urdf::Pose& p) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
  T.linear() = Eigen::Quaterniond(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z)
                   .normalized()
                   .toRotationMatrix();
  return T;
}

// Mass properties of one rigid body, about its COM, in the body's link frame.
struct MassProps {
  double m = 0.0;
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  Eigen::Matrix3d I = Eigen::Matrix3d::Zero();
};

// Adds a part (mass m, COM c, inertia Ic about its COM, all in the link frame).
void mass_add(MassProps* acc, double m, const Eigen::Vector3d& c, const Eigen::Matrix3d& Ic) {
  if (m <= 0.0) return;
  const double mt = acc->m + m;
  const Eigen::Vector3d ct = (acc->m * acc->c + m * c) / mt;
  auto shift = [](double mass, const Eigen::Vector3d& d) {
    return Eigen::Matrix3d(mass * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose()));
  };
  acc->I = acc->I + shift(acc->m, acc->c - ct) + Ic + shift(m, c - ct);
  acc->m = mt;
  acc->c = ct;
}

Eigen::Vector3d v3(const dReal* p) { return Eigen::Vector3d(p[0], p[1], p[2]); }

Eigen::Matrix3d m3(const dReal* R) {
  // ODE rotation matrices are 3x4 row-major.
  Eigen::Matrix3d M;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) M(r, c) = R[r * 4 + c];
  return M;
}

void to_ode_R(const Eigen::Matrix3d& M, dMatrix3 R) {
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) R[r * 4 + c] = M(r, c);
    R[r * 4 + 3] = 0.0;
  }
}

// dInitODE2 / dCloseODE pairing across Arm instances (and threads) in one process.
std::mutex ode_mutex;
int ode_refcount = 0;

}  // namespace

const char* arm_status_str(ArmStatus s) {
  switch (s) {
    case ArmStatus::kOk: return "ok";
    case ArmStatus::kUrdfParse: return "URDF could not be parsed";
    case ArmStatus::kUrdfChain: return "URDF is not a serial chain of 6 revolute joints";
    case ArmStatus::kUrdfMass: return "URDF link without positive mass";
    case ArmStatus::kBadConfig: return "bad arm configuration";
  }
  return "?";
}

struct Arm::Impl {
  dWorldID world = nullptr;
  std::array<dBodyID, kJoints> body{};
  std::array<dJointID, kJoints> hinge{};
  std::array<dJointFeedback, kJoints> fb{};
  std::array<MassProps, kJoints> mass{};
  // Constant transform from link k-1's frame (base for k = 0) to joint k's frame at q = 0,
  // and the joint axis in joint k's frame. Link k frame = joint frame * R(axis, q_k).
  std::array<Eigen::Isometry3d, kJoints> T_prev_joint;
  std::array<Eigen::Vector3d, kJoints> axis;
  Eigen::Isometry3d T_link6_flange = Eigen::Isometry3d::Identity();
};

Arm::Arm() : impl_(new Impl) {}

Arm::~Arm() {
  if (impl_->world) {
    // Destroy the world before dCloseODE (docs/ode-osmesa.md).
    dWorldDestroy(impl_->world);
    impl_->world = nullptr;
    std::lock_guard<std::mutex> lock(ode_mutex);
    if (--ode_refcount == 0) dCloseODE();
  }
  delete impl_;
}

ArmStatus Arm::load(const ArmConfig& cfg, std::string* err) {
  auto fail = [&](ArmStatus s, const std::string& why) {
    if (err) *err = std::string(arm_status_str(s)) + ": " + why;
    return s;
  };
  if (impl_->world) return fail(ArmStatus::kBadConfig, "already loaded");
  if (!(cfg.dt_s > 0.0 && cfg.dt_s <= 0.01)) return fail(ArmStatus::kBadConfig, "dt_s out of (0, 0.01]");
  if (!(cfg.payload_kg >= 0.0 && cfg.payload_kg <= 10.0))
    return fail(ArmStatus::kBadConfig, "payload out of [0, 10] kg");
  if (!(cfg.perturb_pct >= 0.0 && cfg.perturb_pct < 100.0))
    return fail(ArmStatus::kBadConfig, "perturbation out of [0, 100) %");
  cfg_ = cfg;

  urdf::ModelInterfaceSharedPtr model = urdf::parseURDFFile(cfg.urdf_path);
  if (!model) return fail(ArmStatus::kUrdfParse, cfg.urdf_path);
  urdf::LinkConstSharedPtr root = model->getRoot();
  if (!root) return fail(ArmStatus::kUrdfChain, "no root link");

  Rng rng(cfg.seed ^ 0x5EEDA4A1ull);
  joint_names_.clear();

  // Walk the chain: every movable joint starts a new body; links reached through fixed
  // joints are merged into the body they hang from (payload-style), links fixed to the root
  // belong to the world.
  std::array<Eigen::Isometry3d, kJoints> T_base_link0;  // link frames at q = 0
  int k = -1;                                           // current body (-1: world)
  Eigen::Isometry3d T_body_cur = Eigen::Isometry3d::Identity();  // current link in body frame
  urdf::LinkConstSharedPtr link = root;
  Eigen::Isometry3d T_base_cur = Eigen::Isometry3d::Identity();
  bool flange_found = false;

  std::function<void(const urdf::LinkConstSharedPtr&, const Eigen::Isometry3d&, int)> merge_fixed;
  merge_fixed = [&](const urdf::LinkConstSharedPtr& l, const Eigen::Isometry3d& T_body_l, int body) {
    if (body >= 0 && l->inertial) {
      const Eigen::Isometry3d T_l_in = to_iso(l->inertial->origin);
      const Eigen::Isometry3d T_b_in = T_body_l * T_l_in;
      Eigen::Matrix3d Iin;
      const auto& in = *l->inertial;
      Iin << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
      double f = 1.0;
      if (cfg_.perturb_pct > 0.0) f = 1.0 + cfg_.perturb_pct / 100.0 * rng.symmetric();
      mass_add(&impl_->mass[static_cast<size_t>(body)], in.mass * f, T_b_in.translation(),
               f * T_b_in.linear() * Iin * T_b_in.linear().transpose());
    }
    if (l->name == "jaco_flange" && body == kJoints - 1) {
      impl_->T_link6_flange = T_body_l;
      flange_found = true;
    }
    for (const auto& cj : l->child_joints) {
      if (cj->type != urdf::Joint::FIXED) continue;
      urdf::LinkConstSharedPtr child = model->getLink(cj->child_link_name);
      if (child) merge_fixed(child, T_body_l * to_iso(cj->parent_to_joint_origin_transform), body);
    }
  };

  // The chain step: from the current link, find the single movable child joint, possibly
  // behind fixed joints.
  while (true) {
    merge_fixed(link, T_body_cur, k);
    // Search for the movable joint below `link` through fixed joints.
    urdf::JointConstSharedPtr next;
    Eigen::Isometry3d T_cur_parent = Eigen::Isometry3d::Identity();
    int movable = 0;
    std::function<void(const urdf::LinkConstSharedPtr&, const Eigen::Isometry3d&)> find;
    find = [&](const urdf::LinkConstSharedPtr& l, const Eigen::Isometry3d& T) {
      for (const auto& cj : l->child_joints) {
        if (cj->type == urdf::Joint::REVOLUTE || cj->type == urdf::Joint::CONTINUOUS) {
          ++movable;
          next = cj;
          T_cur_parent = T;
        } else if (cj->type == urdf::Joint::FIXED) {
          urdf::LinkConstSharedPtr child = model->getLink(cj->child_link_name);
          if (child) find(child, T * to_iso(cj->parent_to_joint_origin_transform));
        } else {
          ++movable;  // prismatic/floating/planar: not supported, counted as a branch error
          next = nullptr;
        }
      }
    };
    find(link, Eigen::Isometry3d::Identity());
    if (movable == 0) break;
    if (movable > 1 || !next) return fail(ArmStatus::kUrdfChain, "branch or unsupported joint below " + link->name);
    ++k;
    if (k >= kJoints) return fail(ArmStatus::kUrdfChain, "more than 6 movable joints");
    const size_t ku = static_cast<size_t>(k);
    joint_names_.push_back(next->name);
    impl_->T_prev_joint[ku] = T_cur_parent * to_iso(next->parent_to_joint_origin_transform);
    Eigen::Vector3d ax(next->axis.x, next->axis.y, next->axis.z);
    if (ax.norm() < 1e-9) return fail(ArmStatus::kUrdfChain, "zero axis on " + next->name);
    impl_->axis[ku] = ax.normalized();
    T_base_cur = T_base_cur * impl_->T_prev_joint[ku];
    T_base_link0[ku] = T_base_cur;
    T_body_cur = Eigen::Isometry3d::Identity();
    link = model->getLink(next->child_link_name);
    if (!link) return fail(ArmStatus::kUrdfChain, "missing child link of " + next->name);
  }
  if (k != kJoints - 1) return fail(ArmStatus::kUrdfChain, "found " + std::to_string(k + 1) + " movable joints");
  if (!flange_found) impl_->T_link6_flange = Eigen::Isometry3d::Identity();

  // Payload: a 3 cm sphere at the flange.
  if (cfg_.payload_kg > 0.0) {
    const double r = 0.03;
    const double Ip = 0.4 * cfg_.payload_kg * r * r;
    mass_add(&impl_->mass[kJoints - 1], cfg_.payload_kg, impl_->T_link6_flange.translation(),
             Ip * Eigen::Matrix3d::Identity());
  }

  for (size_t j = 0; j < kJoints; ++j) {
    armature_[j] = 0.0;
    if (cfg_.armature && cfg_.armature_scale > 0.0)
      armature_[j] = cfg_.armature_scale * cfg_.rotor_inertia_kgm2[j] * cfg_.gear_ratio[j] * cfg_.gear_ratio[j];
    if (!(impl_->mass[j].m > 0.0)) return fail(ArmStatus::kUrdfMass, "body of joint " + joint_names_[j]);
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(impl_->mass[j].I);
    if (es.eigenvalues().minCoeff() <= 0.0)
      return fail(ArmStatus::kUrdfMass, "inertia not positive definite on body of " + joint_names_[j]);
  }

  {
    std::lock_guard<std::mutex> lock(ode_mutex);
    if (ode_refcount++ == 0) dInitODE2(0);
  }
  impl_->world = dWorldCreate();
  dWorldSetGravity(impl_->world, 0, 0, -cfg_.gravity_mps2);
  dWorldSetERP(impl_->world, cfg_.erp);

  for (size_t j = 0; j < kJoints; ++j) {
    const MassProps& mp = impl_->mass[j];
    dBodyID b = dBodyCreate(impl_->world);
    dMass m;
    dMassSetZero(&m);
    // dMassSetParameters takes I11, I22, I33, I12, I13, I23 (docs/ode-osmesa.md).
    dMassSetParameters(&m, mp.m, 0, 0, 0, mp.I(0, 0), mp.I(1, 1), mp.I(2, 2), mp.I(0, 1), mp.I(0, 2),
                       mp.I(1, 2));
    dBodySetMass(b, &m);
    const Eigen::Isometry3d& T = T_base_link0[j];
    const Eigen::Vector3d p = T * mp.c;
    dBodySetPosition(b, p.x(), p.y(), p.z());
    dMatrix3 R;
    to_ode_R(T.linear(), R);
    dBodySetRotation(b, R);
    dBodySetGyroscopicMode(b, 1);
    impl_->body[j] = b;
  }
  for (size_t j = 0; j < kJoints; ++j) {
    dJointID h = dJointCreateHinge(impl_->world, nullptr);
    // (child, parent) order: the other order flips angle, rate and torque signs.
    dJointAttach(h, impl_->body[j], j == 0 ? nullptr : impl_->body[j - 1]);
    const Eigen::Vector3d anchor = T_base_link0[j].translation();
    const Eigen::Vector3d ax = T_base_link0[j].linear() * impl_->axis[j];
    dJointSetHingeAnchor(h, anchor.x(), anchor.y(), anchor.z());
    dJointSetHingeAxis(h, ax.x(), ax.y(), ax.z());
    // The hinge's velocity-motor row is solved implicitly by ODE. It carries the rotor
    // inertia when there is one, otherwise the Coulomb friction:
    // - rotor inertia J_a: target = the joint rate before the step, CFM = dt / J_a, no force
    //   limit. The soft row applies lambda = -(qd_new - qd_old) / CFM = -J_a qdd, so the
    //   joint-space inertia is exactly M(q) + diag(J_a), stable for any J_a (an explicit
    //   -J_a qdd_prev torque is not once J_a exceeds the link inertia: the wrist's is 60x).
    //   Coulomb friction is then explicit and smooth, Fc tanh(qd / v_s), with v_s chosen so
    //   its slope Fc / v_s stays stable at this step for the joint's lightest inertia.
    // - no rotor inertia: target 0 with force limit Fc, i.e. exact stiction, which the bare
    //   wrist (2e-4 kg m^2) could not carry as an explicit tanh at 2 kHz.
    dJointSetHingeParam(h, dParamVel, 0.0);
    if (armature_[j] > 0.0) {
      dJointSetHingeParam(h, dParamFMax, dInfinity);  // unbounded row: ODE factors it directly
      dJointSetHingeParam(h, dParamCFM, cfg_.dt_s / armature_[j]);
      vs_[j] = std::max(0.005, cfg_.coulomb_Nm[j] * cfg_.dt_s / (0.5 * (2e-4 + armature_[j])));
    } else {
      dJointSetHingeParam(h, dParamFMax, cfg_.friction ? cfg_.coulomb_Nm[j] : 0.0);
      vs_[j] = 0.0;
    }
    dJointSetFeedback(h, &impl_->fb[j]);
    impl_->hinge[j] = h;
  }
  t_s_ = 0.0;
  Vec6 z{};
  set_state(z, z);
  return ArmStatus::kOk;
}

void Arm::set_state(const Vec6& q_rad, const Vec6& qd_rads) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  std::array<Eigen::Vector3d, kJoints> p_joint, a_world, p_com;
  std::array<Eigen::Matrix3d, kJoints> R_link;
  for (size_t j = 0; j < kJoints; ++j) {
    T = T * impl_->T_prev_joint[j];
    p_joint[j] = T.translation();
    a_world[j] = T.linear() * impl_->axis[j];
    T.linear() = T.linear() * Eigen::AngleAxisd(q_rad[j], impl_->axis[j]).toRotationMatrix();
    R_link[j] = T.linear();
    p_com[j] = T * impl_->mass[j].c;
  }
  for (size_t j = 0; j < kJoints; ++j) {
    Eigen::Vector3d w = Eigen::Vector3d::Zero(), v = Eigen::Vector3d::Zero();
    for (size_t i = 0; i <= j; ++i) {
      w += a_world[i] * qd_rads[i];
      v += qd_rads[i] * a_world[i].cross(p_com[j] - p_joint[i]);
    }
    dBodyID b = impl_->body[j];
    dBodySetPosition(b, p_com[j].x(), p_com[j].y(), p_com[j].z());
    dMatrix3 R;
    to_ode_R(R_link[j], R);
    dBodySetRotation(b, R);
    dBodySetLinearVel(b, v.x(), v.y(), v.z());
    dBodySetAngularVel(b, w.x(), w.y(), w.z());
  }
  // Unwrapped angles: ODE reads the hinge modulo 2 pi; keep the whole turns.
  for (size_t j = 0; j < kJoints; ++j) {
    const double raw = dJointGetHingeAngle(impl_->hinge[j]);
    wraps_[j] = static_cast<int64_t>(std::llround((q_rad[j] - raw) / (2.0 * kPi)));
    raw_prev_[j] = raw;
    q_[j] = raw + 2.0 * kPi * static_cast<double>(wraps_[j]);
    qd_[j] = dJointGetHingeAngleRate(impl_->hinge[j]);
    tau_fric_[j] = 0.0;
  }
}

void Arm::read_joints() {
  for (size_t j = 0; j < kJoints; ++j) {
    const double raw = dJointGetHingeAngle(impl_->hinge[j]);
    const double d = raw - raw_prev_[j];
    if (d > kPi) --wraps_[j];
    if (d < -kPi) ++wraps_[j];
    raw_prev_[j] = raw;
    q_[j] = raw + 2.0 * kPi * static_cast<double>(wraps_[j]);
    qd_[j] = dJointGetHingeAngleRate(impl_->hinge[j]);
  }
}

void Arm::step(const Vec6& tau_motor_Nm) {
  Vec6 expl{};  // explicit friction: viscous, plus smooth Coulomb when the motor row is the rotor
  for (size_t j = 0; j < kJoints; ++j) {
    if (cfg_.friction) {
      expl[j] = -cfg_.viscous_Nms[j] * qd_[j];
      if (armature_[j] > 0.0) expl[j] -= cfg_.coulomb_Nm[j] * std::tanh(qd_[j] / vs_[j]);
    }
    if (armature_[j] > 0.0) dJointSetHingeParam(impl_->hinge[j], dParamVel, qd_[j]);
    dJointAddHingeTorque(impl_->hinge[j], tau_motor_Nm[j] + expl[j]);
  }
  dWorldStep(impl_->world, cfg_.dt_s);
  t_s_ += cfg_.dt_s;
  read_joints();
  // The motor row's torque on the link: the couple on the child about the axis (the joint's
  // feedback torque minus the moment of its anchor force about the COM).
  for (size_t j = 0; j < kJoints; ++j) {
    dVector3 anc, ax;
    dJointGetHingeAnchor(impl_->hinge[j], anc);
    dJointGetHingeAxis(impl_->hinge[j], ax);
    const Eigen::Vector3d r = v3(anc) - v3(dBodyGetPosition(impl_->body[j]));
    const Eigen::Vector3d couple = v3(impl_->fb[j].t1) - r.cross(v3(impl_->fb[j].f1));
    const double row = couple.dot(v3(ax));
    if (armature_[j] > 0.0) {
      tau_arm_[j] = row;
      tau_fric_[j] = expl[j];
    } else {
      tau_arm_[j] = 0.0;
      tau_fric_[j] = row + expl[j];
    }
  }
}

Vec6 Arm::gravity_hold_Nm() const {
  Vec6 tau{};
  const Eigen::Vector3d g(0, 0, -cfg_.gravity_mps2);
  for (size_t i = 0; i < kJoints; ++i) {
    dVector3 anc, ax;
    dJointGetHingeAnchor(impl_->hinge[i], anc);
    dJointGetHingeAxis(impl_->hinge[i], ax);
    Eigen::Vector3d moment = Eigen::Vector3d::Zero();
    for (size_t k = i; k < kJoints; ++k) {
      const dReal* pc = dBodyGetPosition(impl_->body[k]);
      moment += (v3(pc) - v3(anc)).cross(impl_->mass[k].m * g);
    }
    tau[i] = -moment.dot(v3(ax));
  }
  return tau;
}

double Arm::energy_J() const {
  double e = 0.0;
  for (size_t k = 0; k < kJoints; ++k) {
    const dBodyID b = impl_->body[k];
    const Eigen::Vector3d v = v3(dBodyGetLinearVel(b));
    const Eigen::Vector3d w = v3(dBodyGetAngularVel(b));
    const Eigen::Matrix3d R = m3(dBodyGetRotation(b));
    const double m = impl_->mass[k].m;
    e += 0.5 * m * v.squaredNorm() + 0.5 * w.dot(R * impl_->mass[k].I * R.transpose() * w);
    e += m * cfg_.gravity_mps2 * dBodyGetPosition(b)[2];
  }
  return e;
}

std::vector<LinkPose> Arm::link_poses() const {
  std::vector<LinkPose> out;
  LinkPose base{Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero()};
  out.push_back(base);
  for (size_t k = 0; k < kJoints; ++k) {
    const dBodyID b = impl_->body[k];
    LinkPose lp;
    lp.R_base_link = m3(dBodyGetRotation(b));
    lp.p_base_com = v3(dBodyGetPosition(b));
    lp.p_base_link = lp.p_base_com - lp.R_base_link * impl_->mass[k].c;
    out.push_back(lp);
  }
  const Eigen::Isometry3d F = T_base_flange();
  out.push_back(LinkPose{F.translation(), F.linear(), F.translation()});
  return out;
}

Eigen::Matrix3d Arm::R_base_link(int j) const {
  return m3(dBodyGetRotation(impl_->body[static_cast<size_t>(j)]));
}

Eigen::Isometry3d Arm::T_base_flange() const {
  const dBodyID b = impl_->body[kJoints - 1];
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = m3(dBodyGetRotation(b));
  T.translation() = v3(dBodyGetPosition(b)) - T.linear() * impl_->mass[kJoints - 1].c;
  return T * impl_->T_link6_flange;
}

}  // namespace hostsim
