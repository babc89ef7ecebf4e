#pragma once
/// \file
/// Exact distances between points and segments in space (the 3-D counterparts of the planar
/// closed forms in distance2d.hpp that the self-overlap checks of a 3-D motion need).
///
/// Templated on the scalar type, allocation-free. Degenerate input is handled: a segment whose
/// ends coincide is a point; parallel segments take the closest pair with the smallest
/// parameter on the first.

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <limits>

namespace hrmplan {

template <class Scalar>
using Vec3 = Eigen::Matrix<Scalar, 3, 1>;

/// Closest points of two sets in space and their distance (`on_first` on the first argument).
template <class Scalar>
struct Closest3 {
  Scalar distance = std::numeric_limits<Scalar>::infinity();  ///< Euclidean distance (>= 0)
  Vec3<Scalar> on_first = Vec3<Scalar>::Zero();               ///< witness on the first set
  Vec3<Scalar> on_second = Vec3<Scalar>::Zero();              ///< witness on the second set
};

/// Distance from point p to segment [a, b]; witnesses: p and the closest segment point.
template <class Scalar>
Closest3<Scalar> point_segment3(const Vec3<Scalar>& p, const Vec3<Scalar>& a, const Vec3<Scalar>& b) {
  const Vec3<Scalar> d = b - a;
  const Scalar dd = d.squaredNorm();
  const Scalar t = dd > Scalar(0) ? std::clamp((p - a).dot(d) / dd, Scalar(0), Scalar(1)) : Scalar(0);
  Closest3<Scalar> c;
  c.on_first = p;
  c.on_second = a + t * d;
  c.distance = (p - c.on_second).norm();
  return c;
}

/// Distance between segments [a0, a1] and [b0, b1]. The minimiser of the squared distance over
/// (s, t) in [0, 1]^2: the unconstrained stationary point clamped to the square, then each
/// parameter re-solved against the other (Ericson, Real-Time Collision Detection, 5.1.9); the
/// result is the exact minimum to rounding, parallel and point segments included.
template <class Scalar>
Closest3<Scalar> segment_segment3(const Vec3<Scalar>& a0, const Vec3<Scalar>& a1, const Vec3<Scalar>& b0,
                                  const Vec3<Scalar>& b1) {
  const Vec3<Scalar> d1 = a1 - a0, d2 = b1 - b0, r = a0 - b0;
  const Scalar a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  Scalar s = 0, t = 0;
  if (!(a > Scalar(0)) && !(e > Scalar(0))) {
    s = t = 0;
  } else if (!(a > Scalar(0))) {
    t = std::clamp(f / e, Scalar(0), Scalar(1));
  } else {
    const Scalar c = d1.dot(r);
    if (!(e > Scalar(0))) {
      s = std::clamp(-c / a, Scalar(0), Scalar(1));
    } else {
      const Scalar b = d1.dot(d2);
      const Scalar denom = a * e - b * b;  // >= 0; 0 for parallel segments
      s = denom > Scalar(0) ? std::clamp((b * f - c * e) / denom, Scalar(0), Scalar(1)) : Scalar(0);
      t = (b * s + f) / e;
      if (t < Scalar(0)) {
        t = 0;
        s = std::clamp(-c / a, Scalar(0), Scalar(1));
      } else if (t > Scalar(1)) {
        t = 1;
        s = std::clamp((b - c) / a, Scalar(0), Scalar(1));
      }
    }
  }
  Closest3<Scalar> out;
  out.on_first = a0 + s * d1;
  out.on_second = b0 + t * d2;
  out.distance = (out.on_first - out.on_second).norm();
  return out;
}

}  // namespace hrmplan
