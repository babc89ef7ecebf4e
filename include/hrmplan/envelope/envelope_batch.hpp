#pragma once
/// \file
/// Vectorised sampling of corner envelopes: many parameter values of one corner, and every
/// corner of a node chain at once (paper Fig. 7c), plus the discretised-arc overlay (Fig. 7d).
///
/// The kernels run on fixed blocks of Eigen arrays (64 bytes: 8 doubles or 16 floats) with no branch per sample; the
/// alpha = 0 limit is blended in arithmetically, per corner. Because the scalar methods of
/// CornerEnvelope call the very same kernel on a single value, the batch results equal the
/// scalar loop exactly (bit for bit) when the compiler does not contract a*b+c into FMA (the
/// default x86-64 flags); with FMA enabled (-march=native) they agree to a few ulp.

#include "hrmplan/envelope/corner_envelope.hpp"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace hrmplan {

namespace detail {
/// The compiled double samplers behind sample_e1/sample_e2<double> (src/envelope/envelope_kernels.cpp):
/// E2 (inner) or E1 of the corner with constants `k` at t[0..n) into x, y. A SIMD kernel chosen
/// at run time ("avx512", "avx2" or "baseline"; GCC x86 builds only, else always "baseline"),
/// bit-identical to the scalar CornerEnvelope::e1/e2 at the default x86-64 flags.
void envelope_sample_double(const CornerConstants<double>& k, bool inner, const double* t, long n, double* x,
                            double* y);
/// Which envelope kernel is active (HRMPLAN_ENVELOPE_ISA=baseline|avx2|avx512 lowers the start-up choice).
const char* envelope_isa();
/// Forces an envelope kernel (tests and benchmarks compare them); false if the CPU lacks it.
bool set_envelope_isa(const std::string& name);
}  // namespace detail

/// E1 of `corner` at parameters t[0..n) (t = theta/alpha in [0, 1]) into x[i], y[i], corner frame.
template <class Scalar>
void sample_e1(const CornerEnvelope<Scalar>& corner, const Scalar* t, Eigen::Index n, Scalar* x, Scalar* y);

/// Trimmed E2 of `corner` at parameters t[0..n) (see CornerEnvelope::e2) into x[i], y[i].
template <class Scalar>
void sample_e2(const CornerEnvelope<Scalar>& corner, const Scalar* t, Eigen::Index n, Scalar* x, Scalar* y);

/// E1 (half_width ignored) or E2 at the parameters `t` (N), as an N x 2 array in the corner frame.
/// \param inner  false: E1; true: the trimmed E2
template <class Scalar>
PointsX2<Scalar> sample_envelope(const CornerEnvelope<Scalar>& corner,
                                 const Eigen::Array<Scalar, Eigen::Dynamic, 1>& t, bool inner);

/// Pose of a corner frame in the world: world = origin + x dir + side * y perp(dir), with
/// perp(dir) = (-dir.y, dir.x). side = +1 for a left (counter-clockwise) turn, -1 for a right one.
template <class Scalar>
struct CornerFrame {
  Vec2<Scalar> origin = Vec2<Scalar>::Zero();   ///< the corner node (world)
  Vec2<Scalar> dir = Vec2<Scalar>(1, 0);        ///< unit direction of the incoming segment (world)
  Scalar side = 1;                              ///< +1 left turn, -1 right turn (mirror)
  /// Maps a corner-frame point to the world.
  Vec2<Scalar> to_world(const Vec2<Scalar>& p) const {
    return origin + p.x() * dir + (side * p.y()) * Vec2<Scalar>(-dir.y(), dir.x());
  }
};

/// The corners of a node chain (K >= 3 nodes): one CornerEnvelope per interior node with its
/// world frame. Node i's deflection is the signed angle from segment i-1 to segment i; its
/// magnitude must not exceed max_deflection (InvalidArgument names the node otherwise).
///
/// This is the per-corner envelope of Fig. 7c: it describes the real follow-the-leader sweep
/// when every segment is at least one link long (then every link spans at most one node). For
/// the exact motion of an arbitrary chain use LinkSweep (link_sweep.hpp).
template <class Scalar>
class CornerChain {
public:
  /// \param nodes          K x 2 node chain (world), K >= 3, consecutive nodes distinct
  /// \param link_length    L (> 0)
  /// \param half_width     d_w (>= 0)
  /// \param max_deflection joint limit in (0, pi/2]
  CornerChain(const Eigen::Ref<const PointsX2<Scalar>>& nodes, Scalar link_length, Scalar half_width = Scalar(0),
              Scalar max_deflection = Scalar(1.5707963267948966));

  int size() const { return int(corners_.size()); }                         ///< number of corners (K - 2)
  const CornerEnvelope<Scalar>& corner(int i) const { return corners_[size_t(i)]; }  ///< corner at node i + 1
  const CornerFrame<Scalar>& frame(int i) const { return frames_[size_t(i)]; }       ///< its world frame
  Scalar signed_deflection(int i) const { return frames_[size_t(i)].side * corners_[size_t(i)].alpha(); }

  /// E1 (inner = false) or E2 of corner i at parameter t, world frame (the scalar twin of sample()).
  Vec2<Scalar> point(int i, Scalar t, bool inner) const;
  /// E1 (inner = false) or E2 of every corner at n >= 2 uniform parameters, world frame:
  /// (size() * n) x 2, corner i in rows [i n, (i + 1) n).
  PointsX2<Scalar> sample(int n, bool inner) const;
  /// Same at given parameters t (N): (size() * N) x 2.
  PointsX2<Scalar> sample(const Eigen::Ref<const Eigen::Array<Scalar, Eigen::Dynamic, 1>>& t, bool inner) const;
  /// Every corner's C_p polygon (CornerEnvelope::region_polygon) in the world frame.
  std::vector<PointsX2<Scalar>> region_polygons(int n, int arc_segments = 0) const;

private:
  std::vector<CornerEnvelope<Scalar>> corners_;
  std::vector<CornerFrame<Scalar>> frames_;
};

/// Nodes of a circular arc discretised into chords of one link length (Fig. 7d): node 0 at
/// angle `start`, each next one a chord L further counter-clockwise (clockwise for span < 0),
/// as many as fit in |span|. Each interior node then has deflection 2 asin(L / (2 radius)).
/// \throws InvalidArgument unless radius > L/2 (> 0), L > 0 and all inputs finite
template <class Scalar>
PointsX2<Scalar> arc_node_chain(const Vec2<Scalar>& center, Scalar radius, Scalar start, Scalar span,
                                Scalar link_length);

}  // namespace hrmplan

#include "hrmplan/envelope/detail/envelope_batch_impl.hpp"
