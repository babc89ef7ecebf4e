// The arm's joints along a 3-D follow-the-leader motion (planning/motion_joints.hpp).
#include "hrmplan/planning/motion_joints.hpp"

#include "hrmplan/core/error.hpp"
#include "hrmplan/kinematics/cable_kinematics.hpp"
#include "hrmplan/planning/detail/stretch_cover.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace hrmplan {

namespace {

// R_z(-heading) (p - t): a world point in the base frame [Rz(heading), t].
Eigen::RowVector3d to_base(const Eigen::RowVector3d& p, double c, double s, const Eigen::RowVector3d& t) {
  const Eigen::RowVector3d d = p - t;
  return Eigen::RowVector3d(c * d.x() + s * d.y(), -s * d.x() + c * d.y(), d.z());
}

// max_j |q_j| and its index.
double peak_of(const Eigen::VectorXd& q, int& joint) {
  Eigen::Index j = 0;
  const double v = q.cwiseAbs().maxCoeff(&j);
  joint = int(j);
  return v;
}

}  // namespace

void check_arm_fits_motion(const Hrmd& model, int links, double link_length) {
  if (model.universal_joints() != links)
    detail::raise<InvalidArgument>("arm model: has ", model.universal_joints(), " universal joints, the motion has ", links,
                                   " links: expected one universal joint per link");
  const double tol = 1e-9 * link_length;
  if (!(std::abs(model.link_length() - link_length) <= tol))
    detail::raise<InvalidArgument>("arm model: link_length ", model.link_length(), " differs from the motion's ", link_length);
  if (!(std::abs(model.tip_offset() - link_length) <= tol))
    detail::raise<InvalidArgument>("arm model: tip_offset ", model.tip_offset(), " differs from the motion's link_length ",
                                   link_length, " (the tip is one link beyond the last pair on a motion)");
}

Eigen::VectorXd arm_joints_of_backbone(const Hrmd& model, const Points3& backbone, double heading, double z0) {
  const int links = int(backbone.rows()) - 1;
  check_arm_fits_motion(model, links, model.link_length());
  const double c = std::cos(heading), s = std::sin(heading);
  const Eigen::RowVector3d t(backbone(0, 0), backbone(0, 1), z0);
  Hrmd::Points local(backbone.rows(), 3);
  for (Eigen::Index k = 0; k < backbone.rows(); ++k) local.row(k) = to_base(backbone.row(k), c, s, t);
  return model.joints_from_backbone(local);
}

Points3 backbone_of_arm_joints(const Hrmd& model, const Eigen::Vector3d& base, double z0, const Eigen::VectorXd& q) {
  Hrmd::Points out(model.num_points(), 3);
  model.world_backbone(base, q, out);
  out.col(2).array() += z0;
  return out;
}

Eigen::VectorXd arm_joints_at(const Hrmd& model, const FollowTheLeader3d& motion, double s) {
  check_arm_fits_motion(model, motion.links(), motion.link_length());
  FollowTheLeader3d::Points bb;
  FollowTheLeader3d::Vector3 base;
  motion.pose(s, bb, base);
  return arm_joints_of_backbone(model, bb, base[2], motion.path()(0, 2));
}

MotionRows arm_joints_at(const Hrmd& model, const FollowTheLeader3d& motion, const Eigen::VectorXd& s) {
  check_arm_fits_motion(model, motion.links(), motion.link_length());
  MotionRows out(s.size(), model.num_joints());
  for (Eigen::Index i = 0; i < s.size(); ++i) out.row(i) = arm_joints_at(model, motion, s[i]).transpose();
  return out;
}

ArmJointPeak max_arm_joint(const Hrmd& model, const FollowTheLeader3d& motion, double s0, double s1,
                           int samples_per_link, double refine_above) {
  check_arm_fits_motion(model, motion.links(), motion.link_length());
  if (!(std::isfinite(s0) && std::isfinite(s1) && s0 <= s1))
    detail::raise<InvalidArgument>("max_arm_joint: expected finite s0 <= s1, got [", s0, ", ", s1, "]");
  if (samples_per_link < 1)
    detail::raise<InvalidArgument>("max_arm_joint: samples_per_link must be >= 1, got ", samples_per_link);
  const double L = motion.link_length();
  s0 = std::clamp(s0, 0.0, motion.length());
  s1 = std::clamp(s1, 0.0, motion.length());
  // Samples: a uniform grid plus the tip positions where a backbone point is on a node (the
  // joints kink there): from node i, chord_ahead once per link gives the tip arc at which the
  // point 1, 2, ... links behind the tip is on it.
  std::vector<double> ss;
  const int grid = std::max(2, int(std::ceil((s1 - s0) / L * samples_per_link)) + 1);
  for (int i = 0; i < grid; ++i) ss.push_back(i == grid - 1 ? s1 : s0 + (s1 - s0) * i / (grid - 1));
  const double x0 = motion.start_arc() + s0, x1 = motion.start_arc() + s1;
  for (int i = 1; i + 1 < motion.nodes(); ++i) {
    double x = motion.node_arc(i);
    for (int m = 0; m <= motion.links() && std::isfinite(x) && x <= x1; ++m) {
      if (x >= x0) ss.push_back(x - motion.start_arc());
      x = motion.chord_ahead(x);
    }
  }
  std::sort(ss.begin(), ss.end());
  ss.erase(std::unique(ss.begin(), ss.end()), ss.end());
  std::vector<double> f(ss.size());
  std::vector<int> jf(ss.size());
  for (size_t i = 0; i < ss.size(); ++i) f[i] = peak_of(arm_joints_at(model, motion, ss[i]), jf[i]);
  ArmJointPeak best;
  for (size_t i = 0; i < ss.size(); ++i)
    if (f[i] > best.angle || best.joint < 0) best = {f[i], ss[i], jf[i]};
  // Refine every local maximum of the samples inside its bracket (golden section on max_j |q_j|).
  const double g = 0.6180339887498949;
  for (size_t i = 0; i < ss.size(); ++i) {
    const bool left = i == 0 || f[i] >= f[i - 1], right = i + 1 == ss.size() || f[i] >= f[i + 1];
    if (!(left && right) || ss.size() < 2 || f[i] < refine_above) continue;
    double a = ss[i == 0 ? 0 : i - 1], b = ss[i + 1 == ss.size() ? i : i + 1];
    int jc = 0, jd = 0;
    double c = b - g * (b - a), d = a + g * (b - a);
    double fc = peak_of(arm_joints_at(model, motion, c), jc), fd = peak_of(arm_joints_at(model, motion, d), jd);
    while (b - a > 1e-9 * L) {
      if (fc > fd) {
        b = d;
        d = c;
        fd = fc;
        jd = jc;
        c = b - g * (b - a);
        fc = peak_of(arm_joints_at(model, motion, c), jc);
      } else {
        a = c;
        c = d;
        fc = fd;
        jc = jd;
        d = a + g * (b - a);
        fd = peak_of(arm_joints_at(model, motion, d), jd);
      }
    }
    if (fc > best.angle) best = {fc, c, jc};
    if (fd > best.angle) best = {fd, d, jd};
  }
  return best;
}

double arm_joint_bound(const Hrmd& model, const FollowTheLeader3d& motion, double s0, double s1, double below) {
  using V3 = Eigen::Vector3d;
  check_arm_fits_motion(model, motion.links(), motion.link_length());
  constexpr double none = std::numeric_limits<double>::infinity();
  const double L = motion.link_length();
  below = std::min(below, 1.5707963267948966);
  if (!(std::isfinite(s0) && std::isfinite(s1) && s0 <= s1)) return none;
  const int n = motion.links();
  const Points3& P = motion.path();
  const double z0 = P(0, 2);
  // Links are between `shortest` and `longest` (see below); `slack` covers the rounding of the
  // sampled arcs, `widen` the node conventions (detail::stretch_cover()).
  const double shortest = L * (1 - 2e-6 * (n + 1)), longest = L * (1 + 2e-6);
  const double slack = 1e-9 * L, widen = 1e-6 * L;
  // Between samples a and b, as chord distances of unit vectors: a bend is at most the mean of
  // its values at a and b plus half its links' shifts (the tent), and at most its value at
  // either plus its links' spreads (the segments their ends stay on); the smaller wins. Each
  // interval also checks what keeps the inverse defined between its samples (NaN otherwise:
  // give up, the exact scan decides).
  constexpr double give_up = std::numeric_limits<double>::quiet_NaN();
  const auto interval = [&](const detail::BackboneSample<3>& a, const detail::BackboneSample<3>& b) {
    // Where the base would lie before path[0], path[0] is taken (a chord up to (links+1) 1e-6 L
    // short, which the inverse may reject); 1e-3 L along, the search meets no such case.
    if (!(a.arc[0] >= 1e-3 * L)) return give_up;
    // A chord is a link long to rounding, or a segment's own length where the node one link
    // behind a point on a node is taken (segments within 1e-6 L of L): every segment the
    // backbone covers stays well inside or well outside that tolerance, so the inverse never
    // sees a link at its edge.
    const int c1 = motion.segment_at_hint(b.arc[size_t(n)] + widen, b.seg[size_t(n)]);
    for (int i = motion.segment_at_hint(a.arc[0] - widen, a.seg[0]); i <= c1; ++i) {
      const double e = std::abs(motion.node_arc(i + 1) - motion.node_arc(i) - L);
      if (e > 0.5e-6 * L && e <= 2e-6 * L) return give_up;
    }
    double worst = 0, shift_prev = 0, spread_prev = 0;
    for (int k = 0; k < n; ++k) {
      const size_t e = size_t(k);
      const double shift = detail::link_shift(b.arc[e] - a.arc[e] + b.arc[e + 1] - a.arc[e + 1] + 2 * slack, shortest, longest);
      const double spread = detail::spread_chord(motion, motion.segment_at_hint(a.arc[e] - widen, a.seg[e]),
                                                motion.segment_at_hint(b.arc[e + 1] + widen, b.seg[e + 1]));
      if (k == 0) {
        // Against the heading (the base frame's x axis) of any base segment between the samples
        // (with positions()' node rule); those segments in the base plane, well inside the
        // inverse's 1e-6 L (interpolated base points are then too).
        const int g = motion.segment_at_hint(b.arc[0], b.seg[0]);
        const double len_g = motion.node_arc(g + 1) - motion.node_arc(g);
        const int h0 = std::min(a.seg[0], motion.segment_at_hint(a.arc[0] - widen, a.seg[0]));
        const int h1 = std::max(b.seg[0], motion.segment_at_hint(b.arc[0] + widen + 1e-9 * len_g, b.seg[0]));
        for (int i = h0; i <= h1; ++i) {
          if (!(std::abs(P(i, 2) - z0) <= 0.5e-6 * L && std::abs(P(i + 1, 2) - z0) <= 0.5e-6 * L)) return give_up;
          const V3 d = motion.direction(i);
          V3 h(d.x(), d.y(), 0.0);
          if (!(h.norm() > 0.5)) return give_up;
          h.normalize();
          const double ha = (h - a.u[0]).norm(), hb = (h - b.u[0]).norm();
          worst = std::max(worst, std::min(0.5 * (ha + hb + shift), std::min(ha, hb) + spread));
        }
      } else {
        const double ba = (a.u[e - 1] - a.u[e]).norm(), bb = (b.u[e - 1] - b.u[e]).norm();
        worst = std::max(worst, std::min(0.5 * (ba + bb + shift_prev + shift), std::min(ba, bb) + spread_prev + spread));
      }
      shift_prev = shift;
      spread_prev = spread;
    }
    return worst;
  };
  s0 = std::clamp(s0, 0.0, motion.length());
  s1 = std::clamp(s1, 0.0, motion.length());
  const int pieces = int(std::ceil(2 * (s1 - s0) / L));
  const double chord = detail::certify_stretch(motion, s0, s1, pieces, 2 * std::sin(0.5 * below), 24, interval);
  return chord < none ? 2 * std::asin(std::min(1.0, 0.5 * chord)) : none;
}

MotionRows cable_lengths_at(const Hrmd& model, const FollowTheLeader3d& motion, const Eigen::VectorXd& s) {
  const CableKinematics<double> cables(model.cables(), model.universal_joints());
  const MotionRows q = arm_joints_at(model, motion, s);
  MotionRows out(s.size(), cables.cables());
  if (s.size() > 0) cables.lengths_batch(q, out);
  return out;
}

}  // namespace hrmplan
