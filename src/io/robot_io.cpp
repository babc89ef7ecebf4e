// Robot JSON files ("format": "hrmplan-robot/1"): read and write HrmParameters.
#include <cmath>
#include <fstream>
#include <sstream>

#include "detail/json_io.hpp"
#include "hrmplan/kinematics/hrm_model.hpp"

namespace hrmplan {
namespace {

using detail::json_io::Kind;
using detail::json_io::Node;
using detail::json_io::type_name;
constexpr const char* kFormat = "hrmplan-robot/1";

class Reader {
public:
  explicit Reader(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    detail::raise<FormatError>(source_, ": ", key, ": ", what);
  }

  double number(const Node& v, const std::string& key) const {
    if (!v.is_number()) fail(key, "expected a number, got " + type_name(v.kind()));
    return v.number();  // finite: the parser refuses numbers beyond the double range
  }

  int integer(const Node& v, const std::string& key) const {
    if (!v.integral()) {
      if (v.is_number()) {
        const double x = v.number();
        if (x == std::floor(x) && std::abs(x) < 2e9) return int(x);
        fail(key, detail::concat("expected an integer, got ", x));
      }
      fail(key, "expected an integer, got " + type_name(v.kind()));
    }
    const long long x = v.integer();
    if (x < -2000000000LL || x > 2000000000LL) fail(key, detail::concat("expected an integer in int range, got ", x));
    return int(x);
  }

  std::string string(const Node& v, const std::string& key) const {
    if (v.kind() != Kind::string) fail(key, "expected a string, got " + type_name(v.kind()));
    return v.string();
  }

  Node array(const Node& v, const std::string& key) const {
    if (!v.is_array()) fail(key, "expected an array, got " + type_name(v.kind()));
    return v;
  }

  HrmParameters read(const Node& j) const {
    if (!j.is_object()) fail("(top level)", "expected an object, got " + type_name(j.kind()));
    const auto format_key = j.find("format");
    if (!format_key) fail("format", std::string("missing required key (expected \"") + kFormat + "\")");
    const std::string format = string(*format_key, "format");
    if (format != kFormat) fail("format", "expected \"" + std::string(kFormat) + "\", got \"" + format + "\"");
    HrmParameters p;
    if (auto v = j.find("units")) p.units = string(*v, "units");
    if (auto v = j.find("universal_joints")) p.universal_joints = integer(*v, "universal_joints");
    if (auto v = j.find("link_length")) p.link_length = number(*v, "link_length");
    if (auto v = j.get("tip_offset")) p.tip_offset = number(*v, "tip_offset");
    if (auto v = j.find("pair_axes")) {
      const Node a = array(*v, "pair_axes");
      for (std::size_t k = 0; k < a.size(); ++k) {
        const std::string key = detail::concat("pair_axes[", k, "]");
        const Node pr = array(a[k], key);
        if (pr.size() != 2) fail(key, detail::concat("expected 2 axis names, got ", pr.size()));
        const std::string a0 = string(pr[0], key + "[0]"), a1 = string(pr[1], key + "[1]");
        if (a0 == "z" && a1 == "-y") {
          p.pair_orders.push_back(PairOrder::yaw_pitch);
        } else if (a0 == "-y" && a1 == "z") {
          p.pair_orders.push_back(PairOrder::pitch_yaw);
        } else {
          fail(key, "expected [\"z\", \"-y\"] or [\"-y\", \"z\"], got [\"" + a0 + "\", \"" + a1 + "\"]");
        }
      }
    }
    if (auto v = j.find("base")) {
      const std::string b = string(*v, "base");
      if (b == "fixed") {
        p.base = BaseType::fixed;
      } else if (b == "differential_drive") {
        p.base = BaseType::differential_drive;
      } else {
        fail("base", "expected \"fixed\" or \"differential_drive\", got \"" + b + "\"");
      }
    }
    if (auto v = j.find("half_width")) p.half_width = number(*v, "half_width");
    if (auto v = j.find("joint_limit")) p.joint_limit = number(*v, "joint_limit");
    if (auto cv = j.find("cables")) {
      const Node& c = *cv;
      if (!c.is_object()) fail("cables", "expected an object, got " + type_name(c.kind()));
      if (auto v = c.find("rho")) p.cables.rho = number(*v, "cables.rho");
      if (auto v = c.find("h")) p.cables.h = number(*v, "cables.h");
      if (auto v = c.find("hole_angles")) {
        const Node a = array(*v, "cables.hole_angles");
        p.cables.hole_angles.clear();
        for (std::size_t i = 0; i < a.size(); ++i)
          p.cables.hole_angles.push_back(number(a[i], detail::concat("cables.hole_angles[", i, "]")));
      }
      if (auto v = c.find("end_joint")) {
        const Node a = array(*v, "cables.end_joint");
        p.cables.end_joint.clear();
        for (std::size_t i = 0; i < a.size(); ++i)
          p.cables.end_joint.push_back(integer(a[i], detail::concat("cables.end_joint[", i, "]")));
      }
    }
    // Range checks share their wording with the constructor: "key: must be ..., got ...".
    const std::string why = p.problem();
    if (!why.empty()) detail::raise<FormatError>(source_, ": ", why);
    return p;
  }

private:
  std::string source_;
};

}  // namespace

HrmParameters parse_robot_json(const std::string& text, const std::string& source) {
  // The shared parser reports syntax errors and numbers beyond the double range (1e999) as a
  // FormatError naming the place.
  const detail::json_io::Document doc(text, source);
  return Reader(source).read(Node(doc, source));
}

HrmParameters read_robot_json(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) detail::raise<FormatError>(path, ": cannot open the robot file for reading");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_robot_json(ss.str(), path);
}

std::string robot_json_text(const HrmParameters& params) {
  params.validate();
  nlohmann::ordered_json j;  // keeps "format" first and the keys in a readable order
  j["format"] = kFormat;
  j["units"] = params.units;
  j["universal_joints"] = params.universal_joints;
  j["link_length"] = params.link_length;
  j["tip_offset"] = params.tip_offset ? *params.tip_offset : params.link_length;
  nlohmann::ordered_json axes = nlohmann::ordered_json::array();
  for (int k = 0; k < params.universal_joints; ++k) {
    const PairOrder o = params.pair_orders.empty() ? (k % 2 == 0 ? PairOrder::yaw_pitch : PairOrder::pitch_yaw)
                                                   : params.pair_orders[std::size_t(k)];
    axes.push_back(o == PairOrder::yaw_pitch ? nlohmann::ordered_json::array({"z", "-y"})
                                            : nlohmann::ordered_json::array({"-y", "z"}));
  }
  j["pair_axes"] = axes;
  j["base"] = to_string(params.base);
  j["half_width"] = params.half_width;
  j["joint_limit"] = params.joint_limit;
  j["cables"] = nlohmann::ordered_json{{"rho", params.cables.rho},
                 {"h", params.cables.h},
                 {"hole_angles", params.cables.hole_angles},
                 {"end_joint", params.cables.end_joint}};
  return j.dump(2) + "\n";
}

void write_robot_json(const std::string& path, const HrmParameters& params) {
  const std::string text = robot_json_text(params);
  // Atomic (a temporary file in the same directory, then a rename): a failed write never leaves
  // a half-written file or clobbers an existing one.
  try {
    detail::json_io::atomic_write(path, text);
  } catch (const FormatError&) {
    throw;
  } catch (const Error& e) {
    throw FormatError(e.what());
  }
}

}  // namespace hrmplan
