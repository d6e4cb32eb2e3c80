// Orocos KDL on the same JACO2 model (peers.md): Frame::DH is classic DH; a segment's inertia
// is expressed in its tip frame = DH frame i, so Table B.1 goes in unchanged.
#include <kdl/chain.hpp>
#include <kdl/chaindynparam.hpp>
#include <kdl/chainfdsolver_recursive_newton_euler.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainidsolver_recursive_newton_euler.hpp>
#include <kdl/chainjnttojacsolver.hpp>

#include <cmath>

#include "bench_common.hpp"

namespace bench {

Result run_kdl(const States& s, int reps, int trials) {
  const DhLink* L = jaco_links();
  KDL::Chain chain;
  for (int i = 0; i < 6; ++i) {
    const KDL::RotationalInertia I(L[i].I[0], L[i].I[1], L[i].I[2], L[i].I[3], L[i].I[4], L[i].I[5]);
    chain.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::RotZ), KDL::Frame::DH(L[i].a, L[i].alpha, L[i].d, 0.0),
                                  KDL::RigidBodyInertia(L[i].m, KDL::Vector(L[i].c[0], L[i].c[1], L[i].c[2]), I)));
  }
  const KDL::Vector g(0, 0, -9.81);
  KDL::ChainFkSolverPos_recursive fk(chain);
  KDL::ChainJntToJacSolver jac(chain);
  KDL::ChainIdSolver_RNE id(chain, g);
  KDL::ChainDynParam dyn(chain, g);
  KDL::ChainFdSolver_RNE fd(chain, g);
  const unsigned n = 6;
  std::vector<KDL::JntArray> q(s.n, KDL::JntArray(n)), qd(s.n, KDL::JntArray(n)), qdd(s.n, KDL::JntArray(n)),
      tau(s.n, KDL::JntArray(n));
  for (size_t i = 0; i < s.n; ++i)
    for (unsigned k = 0; k < n; ++k) {
      q[i](k) = s.q[6 * i + k];
      qd[i](k) = s.qd[6 * i + k];
      qdd[i](k) = s.qdd[6 * i + k];
      tau[i](k) = s.tau[6 * i + k];
    }
  KDL::Frame F;
  KDL::Jacobian J(n);
  KDL::JntArray out(n);
  KDL::JntSpaceInertiaMatrix M(n);
  const KDL::Wrenches fext(chain.getNrOfSegments(), KDL::Wrench::Zero());
  Result r;
  r.name = "Orocos KDL 1.5";
  r.ns[0] = time_ns(s, reps, trials, [&](size_t i) {
    fk.JntToCart(q[i], F);
    sink(F.p.x());
  });
  r.ns[1] = time_ns(s, reps, trials, [&](size_t i) {
    jac.JntToJac(q[i], J);
    sink(J(0, 0));
  });
  r.ns[2] = time_ns(s, reps, trials, [&](size_t i) {
    id.CartToJnt(q[i], qd[i], qdd[i], fext, out);
    sink(out(0));
  });
  r.ns[3] = time_ns(s, reps, trials, [&](size_t i) {
    dyn.JntToMass(q[i], M);
    sink(M(0, 0));
  });
  r.ns[4] = time_ns(s, reps, trials, [&](size_t i) {
    dyn.JntToGravity(q[i], out);
    sink(out(1));
  });
  r.ns[5] = time_ns(s, reps, trials, [&](size_t i) {
    dyn.JntToCoriolis(q[i], qd[i], out);
    sink(out(0));
  });
  r.ns[6] = time_ns(s, reps, trials, [&](size_t i) {
    fd.CartToJnt(q[i], qd[i], tau[i], fext, out);
    sink(out(0));
  });
  KDL::JntArray rq(n), rqd(n), rqdd(n), rt(n);
  for (unsigned k = 0; k < n; ++k) {
    rq(k) = kRefQ[k];
    rqd(k) = kRefQd[k];
    rqdd(k) = kRefQdd[k];
  }
  id.CartToJnt(rq, rqd, rqdd, fext, rt);
  r.tau_ref_err = 0;
  for (unsigned k = 0; k < n; ++k) r.tau_ref_err = std::max(r.tau_ref_err, std::abs(rt(k) - kRefTau[k]));
  return r;
}

}  // namespace bench
