#pragma once
/// \file
/// The valid numeric range of hrmplan's planar geometry.
///
/// The exact planar distances, the follow-the-leader motion and the eq. (15) prediction square
/// lengths and multiply squared lengths (a circle-segment quadratic has terms of the fourth
/// power of the coordinates). So that every intermediate stays finite, coordinates and lengths
/// must have a magnitude of at most max_planar_magnitude<Scalar>(): 1e75 for double, 1e9 for
/// float. Entry points that validate their input (FollowTheLeader, predict_nodes, CornerEnvelope)
/// reject larger finite values with InvalidArgument; the unchecked distance templates
/// (geometry/distance2d.hpp) give finite results inside this range and may overflow outside it.
/// The tolerance of the results is relative to the magnitude of the coordinates (about 1e-15 of
/// it for double), so a tiny length far from the origin is resolved only that well.

#include <cmath>
#include <type_traits>

namespace hrmplan {

/// Largest accepted magnitude of a coordinate or length in the planar geometry (see the file
/// comment): 1e75 for double (and wider types), 1e9 for float.
template <class Scalar>
constexpr Scalar max_planar_magnitude() {
  if constexpr (std::is_same_v<Scalar, float>) {
    return Scalar(1e9);
  } else {
    return Scalar(1e75);
  }
}

/// Smallest accepted length where a length's square must stay a normal number (the robot's
/// link length: its backbone inverse compares squared link lengths): the reciprocal of
/// max_planar_magnitude, 1e-75 for double, 1e-9 for float. A link of 1e-300 once read, and
/// its own straight backbone then failed the spacing check (the squares underflowed to 0).
template <class Scalar>
constexpr Scalar min_planar_length() {
  if constexpr (std::is_same_v<Scalar, float>) {
    return Scalar(1e-9);
  } else {
    return Scalar(1e-75);  // the literal, so that "1e-75" itself is accepted
  }
}

/// min_planar_length<Scalar>() as written in messages: "1e-75" or "1e-09".
template <class Scalar>
constexpr const char* min_planar_length_text() {
  if constexpr (std::is_same_v<Scalar, float>) {
    return "1e-09";
  } else {
    return "1e-75";
  }
}

/// max_planar_magnitude<Scalar>() as written in messages: "1e+75" or "1e+09".
template <class Scalar>
constexpr const char* max_planar_magnitude_text() {
  if constexpr (std::is_same_v<Scalar, float>) {
    return "1e+09";
  } else {
    return "1e+75";
  }
}

/// True when v is finite and |v| <= max_planar_magnitude<Scalar>().
template <class Scalar>
bool in_planar_range(Scalar v) {
  using std::abs;
  return std::isfinite(double(v)) && abs(v) <= max_planar_magnitude<Scalar>();
}

}  // namespace hrmplan
