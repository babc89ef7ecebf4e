#pragma once
// Private helpers of the JSON readers and writers (never installed; nlohmann types stay here).
//
// A Node is a JSON value plus the file name and the key path that led to it, so that every
// error can say `file: obstacles[3].radius: must be > 0, got -2`.

#include "hrmplan/core/error.hpp"
#include "hrmplan/scene/scene.hpp"

#include <nlohmann/json.hpp>

#include <Eigen/Core>

#include <optional>
#include <string>

namespace hrmplan::detail::json_io {

using json = nlohmann::json;
/// Writers use insertion-ordered objects so files read in a natural key order.
using ojson = nlohmann::ordered_json;

/// Shortest decimal form of a double that reads back the same (for messages).
std::string fmt(double v);
/// "object", "array", "string", "number", "boolean" or "null".
std::string type_name(const json& j);
/// Parses JSON text; syntax errors become FormatError "file: invalid JSON at line L, column C: ...".
json parse_text(const std::string& text, const std::string& file);
/// Reads a whole file; FormatError when it cannot be opened.
std::string read_file(const std::string& path);
/// Writes text to path atomically: a temporary file in the same directory, flushed, then renamed
/// over the target. On any failure the temporary is removed and the target is untouched.
void atomic_write(const std::string& path, const std::string& text);
/// Pretty JSON where arrays of numbers (and arrays of those) stay on one line.
std::string dump(const ojson& j);

/// Throws FormatError "file: path: message" (path omitted when empty).
[[noreturn]] void fail(const std::string& file, const std::string& path, const std::string& message);

class Node {
public:
  Node(const json& j, const std::string& file, std::string path) : j_(&j), file_(&file), path_(std::move(path)) {}

  const json& raw() const { return *j_; }
  const std::string& path() const { return path_; }
  const std::string& file() const { return *file_; }
  [[noreturn]] void fail(const std::string& message) const { json_io::fail(*file_, path_, message); }

  /// Key path of a child.
  std::string child_path(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  std::string index_path(std::size_t i) const { return path_ + "[" + std::to_string(i) + "]"; }

  void expect_object() const;
  void expect_array() const;
  bool has(const std::string& key) const;
  /// Required key of an object.
  Node at(const std::string& key) const;
  /// Optional key of an object (a JSON null counts as absent).
  std::optional<Node> get(const std::string& key) const;
  /// Element of an array.
  Node operator[](std::size_t i) const;
  /// Length of an array (throws when not an array).
  std::size_t size() const;

  /// A finite number (integers accepted).
  double number() const;
  /// An integer (a float with an integral value is accepted).
  long long integer() const;
  std::string string() const;
  /// [x, y] (exactly `dim` finite numbers).
  Eigen::VectorXd vector(int dim) const;
  Eigen::Vector2d vec2() const;
  Eigen::Vector3d vec3() const;
  /// An array of at least `min_count` points of `dim` numbers each.
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> points(int dim, std::size_t min_count) const;

private:
  const json* j_;
  const std::string* file_;
  std::string path_;
};

/// JSON array [[x, y], ...] of a point list.
ojson to_json(const Points2& p);
ojson to_json(const Points3& p);
ojson to_json(const Eigen::VectorXd& v);

}  // namespace hrmplan::detail::json_io
