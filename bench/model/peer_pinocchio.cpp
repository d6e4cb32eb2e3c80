// Pinocchio on the same JACO2 model (peers.md): joint i rotates about z of DH frame i-1, so
// joint frames are DH frames i-1; each link's data moves from DH frame i into its joint frame
// through X_i = Tz(d) Tx(a) Rx(alpha). The flange is a frame X_6 on joint 6.
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/multibody.hpp>

#include <cmath>

#include "bench_common.hpp"

namespace bench {

Result run_pinocchio(const States& s, int reps, int trials) {
  namespace pin = pinocchio;
  const DhLink* L = jaco_links();
  pin::Model model;
  auto X = [&](int i) {
    const Eigen::Matrix3d R = Eigen::AngleAxisd(L[i].alpha, Eigen::Vector3d::UnitX()).toRotationMatrix();
    return pin::SE3(R, Eigen::Vector3d(L[i].a, 0.0, L[i].d));  // Tz(d) Tx(a) Rx(alpha)
  };
  pin::JointIndex parent = 0;
  for (int i = 0; i < 6; ++i) {
    const pin::SE3 placement = i == 0 ? pin::SE3::Identity() : X(i - 1);
    parent = model.addJoint(parent, pin::JointModelRZ(), placement, "j" + std::to_string(i + 1));
    Eigen::Matrix3d I;
    I << L[i].I[0], L[i].I[3], L[i].I[4], L[i].I[3], L[i].I[1], L[i].I[5], L[i].I[4], L[i].I[5], L[i].I[2];
    const pin::Inertia Y(L[i].m, Eigen::Vector3d(L[i].c[0], L[i].c[1], L[i].c[2]), I);
    model.appendBodyToJoint(parent, X(i).act(Y), pin::SE3::Identity());
  }
  const auto fid = model.addFrame(pin::Frame("flange", parent, 0, X(5), pin::OP_FRAME));
  model.gravity.linear(Eigen::Vector3d(0, 0, -9.81));
  pin::Data data(model);
  std::vector<Eigen::VectorXd> q(s.n, Eigen::VectorXd(6)), qd = q, qdd = q, tau = q;
  for (size_t i = 0; i < s.n; ++i)
    for (int k = 0; k < 6; ++k) {
      q[i][k] = s.q[6 * i + k];
      qd[i][k] = s.qd[6 * i + k];
      qdd[i][k] = s.qdd[6 * i + k];
      tau[i][k] = s.tau[6 * i + k];
    }
  pin::Data::Matrix6x J(6, 6);
  J.setZero();
  Result r;
  r.name = "Pinocchio";
  r.ns[0] = time_ns(s, reps, trials, [&](size_t i) {
    pin::forwardKinematics(model, data, q[i]);
    pin::updateFramePlacement(model, data, fid);
    sink(data.oMf[fid].translation()[0]);
  });
  r.ns[1] = time_ns(s, reps, trials, [&](size_t i) {
    pin::computeFrameJacobian(model, data, q[i], fid, pin::LOCAL_WORLD_ALIGNED, J);
    sink(J(0, 0));
  });
  r.ns[2] = time_ns(s, reps, trials, [&](size_t i) {
    pin::rnea(model, data, q[i], qd[i], qdd[i]);
    sink(data.tau[0]);
  });
  r.ns[3] = time_ns(s, reps, trials, [&](size_t i) {
    pin::crba(model, data, q[i]);  // upper triangle only
    sink(data.M(0, 0));
  });
  r.ns[4] = time_ns(s, reps, trials, [&](size_t i) {
    pin::computeGeneralizedGravity(model, data, q[i]);
    sink(data.g[1]);
  });
  r.ns[5] = time_ns(s, reps, trials, [&](size_t i) {
    pin::nonLinearEffects(model, data, q[i], qd[i]);
    sink(data.nle[0]);
  });
  r.note[5] = "*";
  r.ns[6] = time_ns(s, reps, trials, [&](size_t i) {
    pin::aba(model, data, q[i], qd[i], tau[i]);
    sink(data.ddq[0]);
  });
  Eigen::VectorXd rq(6), rqd(6), rqdd(6);
  for (int k = 0; k < 6; ++k) {
    rq[k] = kRefQ[k];
    rqd[k] = kRefQd[k];
    rqdd[k] = kRefQdd[k];
  }
  pin::rnea(model, data, rq, rqd, rqdd);
  r.tau_ref_err = 0;
  for (int k = 0; k < 6; ++k) r.tau_ref_err = std::max(r.tau_ref_err, std::abs(data.tau[k] - kRefTau[k]));
  return r;
}

}  // namespace bench
