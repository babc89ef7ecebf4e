// Dynamic safety envelopes, link sweeps and planar clearance queries.
#include "arrays.hpp"
#include "bindings.hpp"

#include "hrmplan/collision/planar_clearance.hpp"
#include "hrmplan/envelope/envelope_batch.hpp"
#include "hrmplan/envelope/link_sweep.hpp"

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <cmath>
#include <optional>
#include <sstream>
#include <string>

namespace hrmplan::python {
namespace {

constexpr double kHalfPi = 1.5707963267948966;

/// Checks an (N, cols) array and returns it as row-major points.
PointsX2<double> points2(const Arr& a, const char* name, py::ssize_t min_rows) {
  if (a.ndim() != 2 || a.shape(1) != 2 || a.shape(0) < min_rows)
    detail::raise(name, ": expected an (N, 2) array with N >= ", min_rows, ", got shape ", shape_of(a));
  PointsX2<double> p(a.shape(0), 2);
  auto r = a.unchecked<2>();
  for (py::ssize_t i = 0; i < a.shape(0); ++i) {
    p(i, 0) = r(i, 0);
    p(i, 1) = r(i, 1);
  }
  return p;
}

py::array_t<double> to_numpy(const PointsX2<double>& p) {
  py::array_t<double> out({p.rows(), Eigen::Index(2)});
  auto w = out.mutable_unchecked<2>();
  for (Eigen::Index i = 0; i < p.rows(); ++i) {
    w(i, 0) = p(i, 0);
    w(i, 1) = p(i, 1);
  }
  return out;
}

void check_samples(int samples) {
  if (samples < 2) detail::raise("samples: expected an integer >= 2, got ", samples);
}

double default_tolerance(double tolerance, double L) { return tolerance > 0 ? tolerance : 1e-4 * L; }

py::object clearance_batch(const SweepRegion<double>& r, const Arr& circles, bool witnesses) {
  if (circles.ndim() != 2 || circles.shape(1) != 3)
    detail::raise("circles: expected an (M, 3) array of [x, y, radius] rows, got shape ", shape_of(circles));
  const py::ssize_t m = circles.shape(0);
  auto c = circles.unchecked<2>();
  py::array_t<double> dist(m), on_body({m, py::ssize_t(2)}), on_other({m, py::ssize_t(2)});
  auto d = dist.mutable_unchecked<1>();
  auto b = on_body.mutable_unchecked<2>();
  auto o = on_other.mutable_unchecked<2>();
  for (py::ssize_t i = 0; i < m; ++i)
    if (!(c(i, 2) >= 0) || !std::isfinite(c(i, 0)) || !std::isfinite(c(i, 1)) || !std::isfinite(c(i, 2)))
      detail::raise("circles[", i, "]: expected finite [x, y, radius] with radius >= 0, got [", c(i, 0), ", ", c(i, 1),
                    ", ", c(i, 2), "]");
  {
  py::gil_scoped_release release;  // the batch is pure C++ on buffers the call holds
  for (py::ssize_t i = 0; i < m; ++i) {
    const Clearance<double> h = circle_clearance(r, Eigen::Vector2d(c(i, 0), c(i, 1)), c(i, 2));
    d(i) = h.distance;
    b(i, 0) = h.on_body.x();
    b(i, 1) = h.on_body.y();
    o(i, 0) = h.on_other.x();
    o(i, 1) = h.on_other.y();
  }
  }
  if (!witnesses) return std::move(dist);
  return py::make_tuple(dist, on_body, on_other);
}

py::object one_result(const Clearance<double>& h, bool witnesses) {
  if (!witnesses) return py::float_(h.distance);
  return py::make_tuple(h.distance, to_numpy(PointsX2<double>(h.on_body.transpose())),
                        to_numpy(PointsX2<double>(h.on_other.transpose())));
}

}  // namespace

void bind_envelope(py::module_& m) {
  m.def(
      "safety_envelope",
      [](double alpha, double link_length, double half_width, int samples, double max_deflection) {
        check_samples(samples);
        const CornerEnvelope<double> c(alpha, link_length, half_width, max_deflection);
        return to_numpy(half_width > 0 ? c.e2_points(samples) : c.e1_points(samples));
      },
      py::arg("alpha"), py::arg("link_length"), py::arg("half_width") = 0.0, py::arg("samples") = 200,
      py::arg("max_deflection") = kHalfPi,
      R"doc(Safety envelope of one corner (paper eqs. 8-14), as a (samples, 2) float64 array.

half_width = 0 gives the centreline envelope E1 (eq. 9; the astroid at 90 degrees), half_width > 0
the inner safety envelope E2 (E1 offset by half_width, trimmed where it meets the offset lines of
the path). Frame: the path comes in along +x to the corner at the origin and leaves at angle alpha.
Samples are uniform in t = theta/alpha in [0, 1] (theta: the link direction).

alpha: deflection in radians, 0 <= alpha <= max_deflection <= pi/2. link_length, half_width: in the
scene's length unit. Raises hrmplan.InvalidArgument for out-of-range or non-finite values.)doc");

  m.def(
      "max_incursion",
      [](py::object alpha, double link_length, double half_width, double max_deflection) -> py::object {
        auto f = [=](double a) { return hrmplan::max_incursion<double>(a, link_length, half_width, max_deflection); };
        if (py::isinstance<py::float_>(alpha) || py::isinstance<py::int_>(alpha)) return py::float_(f(alpha.cast<double>()));
        const Arr a = alpha.cast<Arr>();
        py::array_t<double> out(std::vector<py::ssize_t>(a.shape(), a.shape() + a.ndim()));
        const double* src = a.data();
        double* dst = out.mutable_data();
        for (py::ssize_t i = 0; i < a.size(); ++i) dst[i] = f(src[i]);
        return std::move(out);
      },
      py::arg("alpha"), py::arg("link_length"), py::arg("half_width"), py::arg("max_deflection") = kHalfPi,
      R"doc(Deepest incursion of the body into the inner side of a corner, from the corner along the
inner bisector: (L/2) tan(alpha/2) + half_width (89.25 for L = 128.5, d_w = 25, alpha = pi/2), or
half_width / cos(alpha/2) when the offset lines meet beyond E2 (half_width > 1.2 L).

alpha: a float or an array of any shape (radians, each in [0, max_deflection]); returns the same
shape. Lengths in the scene's unit.)doc");

  m.def(
      "swept_region",
      [](double alpha, double link_length, double half_width, int samples, double max_deflection, int arc_segments) {
        check_samples(samples);
        return to_numpy(CornerEnvelope<double>(alpha, link_length, half_width, max_deflection)
                            .region_polygon(samples, arc_segments));
      },
      py::arg("alpha"), py::arg("link_length"), py::arg("half_width") = 0.0, py::arg("samples") = 200,
      py::arg("max_deflection") = kHalfPi, py::arg("arc_segments") = 0,
      R"doc(The potential collision region C_p of one corner as a closed polygon (M, 2), counter-clockwise,
last vertex not repeated: between the outer envelope E3 (the path offset on the convex side) and the
inner envelope E2 sampled at `samples` points, closed by cross lines at the corner's span. It contains
the exact region (E2's chords and the circumscribed corner arc lie outside it). For half_width = 0 it
is the centreline sweep between the path and E1. The corner arc of E3 uses arc_segments circumscribed
chords (0: 16 per 90 degrees). Same frame and units as safety_envelope.)doc");

  m.def(
      "envelope_area",
      [](double alpha, double link_length, double half_width, double max_deflection) {
        return CornerEnvelope<double>(alpha, link_length, half_width, max_deflection).area();
      },
      py::arg("alpha"), py::arg("link_length"), py::arg("half_width") = 0.0, py::arg("max_deflection") = kHalfPi,
      "Exact area of C_p (closed form), in squared length units; 3 pi L^2 / 32 at alpha = pi/2, half_width = 0.");

  m.def(
      "chain_safety_envelopes",
      [](const Arr& nodes, double link_length, double half_width, int samples, double max_deflection) {
        check_samples(samples);
        const PointsX2<double> pts = points2(nodes, "nodes", 3);
        std::size_t corners = 0;
        PointsX2<double> all;
        {
          py::gil_scoped_release release;
          const CornerChain<double> chain(pts, link_length, half_width, max_deflection);
          all = chain.sample(samples, half_width > 0);
          corners = chain.size();
        }
        py::array_t<double> out({py::ssize_t(corners), py::ssize_t(samples), py::ssize_t(2)});
        std::copy(all.data(), all.data() + all.size(), out.mutable_data());
        return out;
      },
      py::arg("nodes"), py::arg("link_length"), py::arg("half_width") = 0.0, py::arg("samples") = 200,
      py::arg("max_deflection") = kHalfPi,
      R"doc(E1 (half_width = 0) or E2 of every interior node of a node chain (Fig. 7c), in the world frame:
nodes (K, 2) -> (K - 2, samples, 2). Each node's |deflection| must be <= max_deflection. Valid as the
motion's envelope when every segment is at least one link long; see link_sweep for any chain.)doc");

  m.def(
      "chain_swept_regions",
      [](const Arr& nodes, double link_length, double half_width, int samples, double max_deflection) {
        check_samples(samples);
        const CornerChain<double> chain(points2(nodes, "nodes", 3), link_length, half_width, max_deflection);
        py::list out;
        for (const auto& p : chain.region_polygons(samples)) out.append(to_numpy(p));
        return out;
      },
      py::arg("nodes"), py::arg("link_length"), py::arg("half_width") = 0.0, py::arg("samples") = 200,
      py::arg("max_deflection") = kHalfPi,
      "Every interior node's C_p polygon (list of (M_i, 2) arrays, world frame); their union is the chain's region.");

  m.def(
      "arc_node_chain",
      [](const Arr& center, double radius, double start, double span, double link_length) {
        if (center.ndim() != 1 || center.shape(0) != 2) detail::raise("center: expected shape (2,), got ", shape_of(center));
        return to_numpy(hrmplan::arc_node_chain<double>(Eigen::Vector2d(center.data()[0], center.data()[1]), radius,
                                                        start, span, link_length));
      },
      py::arg("center"), py::arg("radius"), py::arg("start"), py::arg("span"), py::arg("link_length"),
      "Nodes (K, 2) of a circular arc cut into chords of one link length (Fig. 7d), from angle start over span (rad).");

  py::class_<SweepRegion<double>>(m, "SweepRegion", R"doc(A conservative cover of a swept link centreline
(polygons and segments) with the capsule radius. Distances against it are never larger than the true
clearance of the moving capsules and at most error_bound (+ rounding) smaller; a contact is never
reported as clearance > 0.)doc")
      .def_property_readonly("half_width", &SweepRegion<double>::half_width, "capsule radius d_w")
      .def_property_readonly("error_bound", &SweepRegion<double>::error_bound,
                             "largest Hausdorff excess of the cover over the true centreline sweep")
      .def_property_readonly(
          "pieces",
          [](const SweepRegion<double>& r) {
            py::list out;
            for (const auto& p : r.pieces()) out.append(to_numpy(p.points));
            return out;
          },
          "the cover's pieces: (M_i, 2) polygons (or 2-row segments), world frame")
      .def(
          "circle_clearance",
          [](const SweepRegion<double>& r, const Arr& circles, bool witnesses) { return clearance_batch(r, circles, witnesses); },
          py::arg("circles"), py::arg("witnesses") = false,
          R"doc(Signed clearance of many solid discs: circles (M, 3) rows [x, y, radius] -> distances (M,)
(negative: overlap); with witnesses=True also on_body (M, 2) and on_other (M, 2).)doc")
      .def(
          "polygon_clearance",
          [](const SweepRegion<double>& r, const Arr& pts, bool witnesses) {
            return one_result(polygon_clearance(r, points2(pts, "polygon", 3)), witnesses);
          },
          py::arg("polygon"), py::arg("witnesses") = false, "Signed clearance of a solid simple polygon (N, 2), N >= 3.")
      .def(
          "polyline_clearance",
          [](const SweepRegion<double>& r, const Arr& pts, bool witnesses) {
            return one_result(polyline_clearance(r, points2(pts, "polyline", 2)), witnesses);
          },
          py::arg("polyline"), py::arg("witnesses") = false, "Signed clearance of a polyline wall (N, 2), N >= 2.")
      .def(
          "arc_clearance",
          [](const SweepRegion<double>& r, const Arr& center, double radius, double start, double end, bool witnesses) {
            if (center.ndim() != 1 || center.shape(0) != 2) detail::raise("center: expected shape (2,), got ", shape_of(center));
            const auto a = ArcGeometry<double>::from_angles(Eigen::Vector2d(center.data()[0], center.data()[1]), radius, start, end);
            return one_result(arc_clearance(r, a), witnesses);
          },
          py::arg("center"), py::arg("radius"), py::arg("start"), py::arg("end"), py::arg("witnesses") = false,
          "Signed clearance of an arc wall, counter-clockwise from start to end (rad) as in the scene format.");

  m.def(
      "corner_sweep",
      [](double alpha, double link_length, double half_width, double tolerance, double max_deflection) {
        const CornerEnvelope<double> c(alpha, link_length, half_width, max_deflection);
        return corner_sweep(c, default_tolerance(tolerance, link_length));
      },
      py::arg("alpha"), py::arg("link_length"), py::arg("half_width") = 0.0, py::arg("tolerance") = 0.0,
      py::arg("max_deflection") = kHalfPi,
      "Swept body of one corner (paper frame) as a SweepRegion; tolerance <= 0 means 1e-4 link_length.");

  m.def(
      "link_sweep",
      [](const Arr& path, int links, double link_length, double half_width, double tolerance, std::optional<double> tip_from,
         std::optional<double> tip_to, double max_deflection) {
        const PointsX2<double> pts = points2(path, "path", 2);
        py::gil_scoped_release release;  // the sweep of a long chain is the expensive part
        const FollowTheLeaderd motion(pts, links, link_length, NodeSpacing::any, max_deflection);
        const double nan = std::numeric_limits<double>::quiet_NaN();
        const LinkSweep s(motion, half_width, default_tolerance(tolerance, link_length), tip_from.value_or(nan),
                          tip_to.value_or(nan));
        return s.region();
      },
      py::arg("path"), py::arg("links"), py::arg("link_length"), py::arg("half_width") = 0.0, py::arg("tolerance") = 0.0,
      py::arg("tip_from") = py::none(), py::arg("tip_to") = py::none(), py::arg("max_deflection") = kHalfPi,
      R"doc(Swept body of the whole follow-the-leader motion of a node chain path (K, 2) (base first,
path[0..links] the start backbone), optionally only for tip arc lengths in [tip_from, tip_to], measured
from path[0] (FollowTheLeader.start_arc + s; any node spacing after the start backbone). Correct
for every link, including links that straddle two nodes after short segments. tolerance <= 0 means
1e-4 link_length. Returns a SweepRegion for the clearance queries.)doc");
}

}  // namespace hrmplan::python
