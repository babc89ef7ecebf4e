// Robot JSON files ("format": "hrmplan-robot/1"): read and write HrmParameters.
#include <cmath>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "detail/json_io.hpp"
#include "hrmplan/kinematics/hrm_model.hpp"

namespace hrmplan {
namespace {

using nlohmann::json;
constexpr const char* kFormat = "hrmplan-robot/1";

class Reader {
public:
  explicit Reader(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    detail::raise<FormatError>(source_, ": ", key, ": ", what);
  }

  static std::string type_of(const json& v) { return v.type_name(); }

  double number(const json& v, const std::string& key) const {
    if (!v.is_number()) fail(key, "expected a number, got " + type_of(v));
    const double x = v.get<double>();
    if (!std::isfinite(x)) fail(key, detail::concat("expected a finite number, got ", x));
    return x;
  }

  int integer(const json& v, const std::string& key) const {
    if (!v.is_number_integer()) {
      if (v.is_number_float()) {
        const double x = v.get<double>();
        if (std::isfinite(x) && x == std::floor(x) && std::abs(x) < 2e9) return int(x);
        fail(key, detail::concat("expected an integer, got ", x));
      }
      fail(key, "expected an integer, got " + type_of(v));
    }
    const auto x = v.get<long long>();
    if (x < -2000000000LL || x > 2000000000LL) fail(key, detail::concat("expected an integer in int range, got ", x));
    return int(x);
  }

  std::string string(const json& v, const std::string& key) const {
    if (!v.is_string()) fail(key, "expected a string, got " + type_of(v));
    return v.get<std::string>();
  }

  const json& array(const json& v, const std::string& key) const {
    if (!v.is_array()) fail(key, "expected an array, got " + type_of(v));
    return v;
  }

  HrmParameters read(const json& j) const {
    if (!j.is_object()) fail("(top level)", "expected an object, got " + type_of(j));
    if (!j.contains("format")) fail("format", std::string("missing required key (expected \"") + kFormat + "\")");
    const std::string format = string(j["format"], "format");
    if (format != kFormat) fail("format", "expected \"" + std::string(kFormat) + "\", got \"" + format + "\"");
    HrmParameters p;
    if (j.contains("units")) p.units = string(j["units"], "units");
    if (j.contains("universal_joints")) p.universal_joints = integer(j["universal_joints"], "universal_joints");
    if (j.contains("link_length")) p.link_length = number(j["link_length"], "link_length");
    if (j.contains("tip_offset") && !j["tip_offset"].is_null()) p.tip_offset = number(j["tip_offset"], "tip_offset");
    if (j.contains("pair_axes")) {
      const json& a = array(j["pair_axes"], "pair_axes");
      for (std::size_t k = 0; k < a.size(); ++k) {
        const std::string key = detail::concat("pair_axes[", k, "]");
        const json& pr = array(a[k], key);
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
    if (j.contains("base")) {
      const std::string b = string(j["base"], "base");
      if (b == "fixed") {
        p.base = BaseType::fixed;
      } else if (b == "differential_drive") {
        p.base = BaseType::differential_drive;
      } else {
        fail("base", "expected \"fixed\" or \"differential_drive\", got \"" + b + "\"");
      }
    }
    if (j.contains("half_width")) p.half_width = number(j["half_width"], "half_width");
    if (j.contains("joint_limit")) p.joint_limit = number(j["joint_limit"], "joint_limit");
    if (j.contains("cables")) {
      const json& c = j["cables"];
      if (!c.is_object()) fail("cables", "expected an object, got " + type_of(c));
      if (c.contains("rho")) p.cables.rho = number(c["rho"], "cables.rho");
      if (c.contains("h")) p.cables.h = number(c["h"], "cables.h");
      if (c.contains("hole_angles")) {
        const json& a = array(c["hole_angles"], "cables.hole_angles");
        p.cables.hole_angles.clear();
        for (std::size_t i = 0; i < a.size(); ++i)
          p.cables.hole_angles.push_back(number(a[i], detail::concat("cables.hole_angles[", i, "]")));
      }
      if (c.contains("end_joint")) {
        const json& a = array(c["end_joint"], "cables.end_joint");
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
  // The shared parser turns every nlohmann exception (syntax errors, but also number overflow
  // such as 1e999, which nlohmann reports as out_of_range) into a FormatError naming the place.
  const json j = detail::json_io::parse_text(text, source);
  return Reader(source).read(j);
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
