#pragma once
/// \file
/// Configuration prediction, eq. (15) of the paper: the next follow-the-leader nodes on a
/// reference curve.
///
/// The reference is a planar polyline C_ref (M x 2, row-major, the tip's reference path, start
/// first). Given the previous node G_{i-1} (first call: the tip P_E = G_0), the next node G_i is a
/// point of C_ref at exactly L_d (the link length) from G_{i-1}:
///
///     min ||G_i - P_t||  s.t.  ||G_i - G_{i-1}|| = L_d,  G_i in C_ref          (15)
///
/// Eq. (15) taken literally picks, among all intersections of C_ref with the circle of radius
/// L_d about G_{i-1}, the one nearest the target P_t. When the curve winds (doubles back, or
/// passes near itself, as it does around obstacles), the nearest-to-target intersection can lie
/// on a later turn of the curve and the tracker would skip a whole part of it, or on an earlier
/// part and it would go backwards. A follow-the-leader tracker wants to progress along the
/// curve, so the default rule (`PredictionRule::first_beyond`) is:
///
///   G_i is the intersection with the smallest arc-length position s strictly greater than the
///   previous node's curve position s_{i-1}.
///
/// On a curve that does not wind within L_d both rules give the same node (the first crossing
/// beyond the previous node is then the only one ahead). `PredictionRule::nearest_target` is
/// eq. (15) restricted to intersections ahead of s_{i-1} (never backwards).
///
/// The previous node's curve position s_{i-1} is either given (a tracker keeps it between calls)
/// or taken as the closest point of the curve to G_{i-1} (the first such point on ties). Nodes
/// predicted in one call chain: each next node uses the exact s of the one before.
///
/// End of the reference: when no intersection lies ahead but the curve's end point is within
/// L_d of the previous node (and not at it), the end point is the last node (the plan format
/// allows a shorter last segment) and the status is `reached_end`. When the previous node
/// already is the end point there is nothing to predict (`at_end`). When no point ahead on the
/// curve is at L_d and the end is farther than L_d, the status is `no_intersection` (with the
/// nodes found before); that only happens when G_{i-1} lies off the curve (moved by Algorithm 1,
/// line 11) and more than L_d from all of the curve ahead. Nodes stop at the curve's end: the reference should end at
/// the target.
///
/// Intersections are exact: the circle-segment quadratic is solved in its cancellation-free
/// form and the root polished by one Newton step, so nodes are L_d apart to rounding
/// (about 1e-15 relative for coordinates within 100 L_d of each other).

#include "hrmplan/geometry/distance2d.hpp"

#include <Eigen/Core>

#include <optional>
#include <type_traits>
#include <string>

namespace hrmplan {

/// N x Dim row-major point list of a given scalar type.
template <class Scalar, int Dim>
using PointsN = Eigen::Matrix<Scalar, Eigen::Dynamic, Dim, Eigen::RowMajor>;
/// N x 2 row-major point list of a given scalar type.
template <class Scalar>
using PointsN2 = PointsN<Scalar, 2>;
/// A read-only view of an M x Dim polyline. Dim is not deduced from it (a Points2 argument is not
/// a Ref): it defaults to 2, or comes from the point arguments, or is given (`<double, 3>`).
template <class Scalar, int Dim>
using PolylineRef = typename std::enable_if<true, Eigen::Ref<const PointsN<Scalar, Dim>>>::type;
/// A point of dimension Dim.
template <class Scalar, int Dim>
using VecN = Eigen::Matrix<Scalar, Dim, 1>;

/// Which intersection of the curve with the circle about the previous node becomes the next node.
enum class PredictionRule {
  first_beyond,    ///< the first intersection along the curve beyond the previous node (default)
  nearest_target,  ///< eq. (15): among the intersections beyond the previous node, the nearest the target
};

/// Outcome of a prediction. `ok` and `reached_end` are successes.
enum class PredictionStatus {
  ok,               ///< all requested nodes found, each exactly L_d from its predecessor
  reached_end,      ///< the last node returned is the curve's end point, at most L_d from its predecessor
  at_end,           ///< the previous node is already the curve's end point: nothing to predict
  no_intersection,  ///< no point ahead on the curve is at L_d and the end is farther than L_d
};

/// "ok", "reached_end", "at_end" or "no_intersection".
const char* to_string(PredictionStatus status);
/// "first_beyond" or "nearest_target".
const char* to_string(PredictionRule rule);
/// Parses the names of to_string(PredictionRule); throws InvalidArgument otherwise.
PredictionRule prediction_rule_from_string(const std::string& name);

/// The closest point of a polyline to a query point.
template <class Scalar, int Dim = 2>
struct PolylineProjection {
  Scalar s = 0;                            ///< arc length of the closest point from the first vertex
  VecN<Scalar, Dim> point = VecN<Scalar, Dim>::Zero();  ///< the closest point
  Scalar distance = 0;                     ///< its distance to the query point
  Eigen::Index segment = 0;                ///< index of the segment it lies on (rows segment, segment+1)
};

/// Result of predict_nodes().
template <class Scalar, int Dim = 2>
struct NodePrediction {
  PointsN<Scalar, Dim> nodes;                     ///< predicted nodes G_i, G_{i+1}, ... (k x Dim, k <= count)
  Eigen::Matrix<Scalar, Eigen::Dynamic, 1> s;     ///< their arc-length positions on the reference (k)
  PredictionStatus status = PredictionStatus::ok; ///< why the prediction stopped
  std::string message;                            ///< empty on `ok`; otherwise what happened, where
  /// True for `ok` and `reached_end` (nodes were produced or the end was reached cleanly).
  explicit operator bool() const {
    return status == PredictionStatus::ok || status == PredictionStatus::reached_end;
  }
};

// The polyline functions and the prediction work in the plane (Dim = 2, the default) and in
// space (Dim = 3: circles become spheres of radius L_d about the previous node).

/// Total arc length of a polyline (M x Dim, M >= 1).
template <class Scalar, int Dim = 2>
Scalar polyline_length(const PolylineRef<Scalar, Dim>& polyline);

/// The point at arc length s (clamped to [0, length]) of a polyline (M x Dim, M >= 1).
template <class Scalar, int Dim = 2>
VecN<Scalar, Dim> polyline_point_at(const PolylineRef<Scalar, Dim>& polyline, Scalar s);

/// Closest point of a polyline (M x Dim, M >= 1) to p; on ties the one with the smallest s.
template <class Scalar, int Dim = 2>
PolylineProjection<Scalar, Dim> project_onto_polyline(const PolylineRef<Scalar, Dim>& polyline,
                                                      const VecN<Scalar, Dim>& p);

/// Predicts up to `count` follow-the-leader nodes on `reference` after `previous`, eq. (15).
///
/// \param reference   the reference curve C_ref, M x Dim (M >= 2), start first; finite
/// \param previous    the previous node G_{i-1} (G_0 = the tip P_E on the first call)
/// \param target      the target P_t (used by `PredictionRule::nearest_target`; must be finite)
/// \param link_length L_d > 0, the node spacing (the robot's link length), same unit as the points
/// \param count       number of nodes wanted (>= 1); the paper's Algorithm 1 asks for 5 (G_i..G_{i+4})
/// \param s_previous  curve position of `previous` (arc length from reference row 0); when absent,
///                    that of its closest point on the curve
/// \param rule        which intersection to take (see the file comment)
/// \throws InvalidArgument on a bad argument (named, with its value)
template <class Scalar, int Dim = 2>
NodePrediction<Scalar, Dim> predict_nodes(const PolylineRef<Scalar, Dim>& reference,
                                          const VecN<Scalar, Dim>& previous, const VecN<Scalar, Dim>& target,
                                          Scalar link_length, int count,
                                          std::optional<Scalar> s_previous = std::nullopt,
                                          PredictionRule rule = PredictionRule::first_beyond);

using NodePredictiond = NodePrediction<double>;
using NodePredictionf = NodePrediction<float>;

}  // namespace hrmplan

#include "hrmplan/planning/detail/configuration_prediction.hxx"

namespace hrmplan {
extern template double polyline_length<double>(const Eigen::Ref<const PointsN2<double>>&);
extern template Vec2<double> polyline_point_at<double>(const Eigen::Ref<const PointsN2<double>>&, double);
extern template PolylineProjection<double> project_onto_polyline<double>(const Eigen::Ref<const PointsN2<double>>&,
                                                                        const Vec2<double>&);
extern template NodePrediction<double> predict_nodes<double>(const Eigen::Ref<const PointsN2<double>>&,
                                                             const Vec2<double>&, const Vec2<double>&, double, int,
                                                             std::optional<double>, PredictionRule);
extern template double polyline_length<double, 3>(const Eigen::Ref<const PointsN<double, 3>>&);
extern template VecN<double, 3> polyline_point_at<double, 3>(const Eigen::Ref<const PointsN<double, 3>>&, double);
extern template PolylineProjection<double, 3> project_onto_polyline<double, 3>(const Eigen::Ref<const PointsN<double, 3>>&,
                                                                               const VecN<double, 3>&);
extern template NodePrediction<double, 3> predict_nodes<double, 3>(const Eigen::Ref<const PointsN<double, 3>>&,
                                                                   const VecN<double, 3>&, const VecN<double, 3>&, double,
                                                                   int, std::optional<double>, PredictionRule);
}  // namespace hrmplan
