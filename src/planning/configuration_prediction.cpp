// Explicit double instantiations of planning/configuration_prediction.hpp and the string forms.
#include "hrmplan/planning/configuration_prediction.hpp"

namespace hrmplan {

const char* to_string(PredictionStatus status) {
  switch (status) {
    case PredictionStatus::ok: return "ok";
    case PredictionStatus::reached_end: return "reached_end";
    case PredictionStatus::at_end: return "at_end";
    case PredictionStatus::no_intersection: return "no_intersection";
  }
  return "unknown";
}

const char* to_string(PredictionRule rule) {
  switch (rule) {
    case PredictionRule::first_beyond: return "first_beyond";
    case PredictionRule::nearest_target: return "nearest_target";
  }
  return "unknown";
}

PredictionRule prediction_rule_from_string(const std::string& name) {
  if (name == "first_beyond") return PredictionRule::first_beyond;
  if (name == "nearest_target") return PredictionRule::nearest_target;
  detail::raise<InvalidArgument>("rule: expected \"first_beyond\" or \"nearest_target\", got \"", name, "\"");
}

template double polyline_length<double>(const Eigen::Ref<const PointsN2<double>>&);
template Vec2<double> polyline_point_at<double>(const Eigen::Ref<const PointsN2<double>>&, double);
template PolylineProjection<double> project_onto_polyline<double>(const Eigen::Ref<const PointsN2<double>>&,
                                                                 const Vec2<double>&);
template NodePrediction<double> predict_nodes<double>(const Eigen::Ref<const PointsN2<double>>&, const Vec2<double>&,
                                                      const Vec2<double>&, double, int, std::optional<double>,
                                                      PredictionRule);
template double polyline_length<double, 3>(const Eigen::Ref<const PointsN<double, 3>>&);
template VecN<double, 3> polyline_point_at<double, 3>(const Eigen::Ref<const PointsN<double, 3>>&, double);
template PolylineProjection<double, 3> project_onto_polyline<double, 3>(const Eigen::Ref<const PointsN<double, 3>>&,
                                                                        const VecN<double, 3>&);
template NodePrediction<double, 3> predict_nodes<double, 3>(const Eigen::Ref<const PointsN<double, 3>>&,
                                                            const VecN<double, 3>&, const VecN<double, 3>&, double, int,
                                                            std::optional<double>, PredictionRule);

}  // namespace hrmplan
