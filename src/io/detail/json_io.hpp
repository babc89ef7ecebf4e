#pragma once
// Private helpers of the JSON readers and writers (never installed). Readers parse with
// Document (json_document.hpp); writers build nlohmann::ordered_json and dump() it.
//
// A Node is a value of a Document plus the file name; it can spell out the key path that led to
// it, so that every error can say `file: obstacles[3].radius: must be > 0, got -2`.

#include "hrmplan/core/error.hpp"
#include "hrmplan/scene/scene.hpp"

#include "json_document.hpp"

#include <nlohmann/json.hpp>

#include <Eigen/Core>

#include <optional>
#include <string>

namespace hrmplan::detail::json_io {

/// Writers use insertion-ordered objects so files read in a natural key order.
using ojson = nlohmann::ordered_json;

/// Shortest decimal form of a double that reads back the same (for messages).
std::string fmt(double v);
/// "object", "array", "string", "number", "boolean" or "null".
std::string type_name(Kind k);
/// Reads a whole file; FormatError when it cannot be opened.
std::string read_file(const std::string& path);
/// Writes text to path atomically: a temporary file in the same directory, flushed, then renamed
/// over the target. On any failure the temporary is removed and the target is untouched.
void atomic_write(const std::string& path, const std::string& text);
/// Pretty JSON where arrays of numbers (and arrays of those) stay on one line.
std::string dump(const ojson& j);

/// Throws FormatError "file: path: message" (path omitted when empty).
[[noreturn]] void fail(const std::string& file, const std::string& path, const std::string& message);

/// A value of a parsed Document with the file name; its key path is spelled out only for a
/// message (path()). Cheap to copy; the Document and the file name must outlive it.
class Node {
public:
  Node(const Document& doc, const std::string& file) : d_(&doc), v_(doc.root()), file_(&file) {}
  Node(const Document& doc, std::uint32_t v, const std::string& file) : d_(&doc), v_(v), file_(&file) {}

  std::string path() const { return d_->path(v_); }
  const std::string& file() const { return *file_; }
  [[noreturn]] void fail(const std::string& message) const { json_io::fail(*file_, path(), message); }

  /// Key path of a child.
  std::string child_path(const std::string& key) const {
    const std::string p = path();
    return p.empty() ? key : p + "." + key;
  }
  std::string index_path(std::size_t i) const { return path() + "[" + std::to_string(i) + "]"; }

  Kind kind() const { return d_->kind(v_); }
  bool is_number() const { return kind() == Kind::number; }
  bool is_array() const { return kind() == Kind::array; }
  bool is_object() const { return kind() == Kind::object; }
  bool is_null() const { return kind() == Kind::null; }

  void expect_object() const;
  void expect_array() const;
  bool has(const std::string& key) const;
  /// Required key of an object.
  Node at(const std::string& key) const;
  /// Optional key of an object (a JSON null counts as absent).
  std::optional<Node> get(const std::string& key) const;
  /// Optional key of an object, a JSON null included.
  std::optional<Node> find(const std::string& key) const;
  /// Element of an array.
  Node operator[](std::size_t i) const;
  /// Length of an array (throws when not an array).
  std::size_t size() const;
  /// Members of an object, in file order (throws when not an object).
  std::size_t member_count() const;
  std::string key(std::size_t i) const { return std::string(d_->key(v_, std::uint32_t(i))); }
  Node member(std::size_t i) const { return Node(*d_, d_->member(v_, std::uint32_t(i)), *file_); }

  /// A finite number (integers accepted).
  double number() const;
  /// An integer (a float with an integral value is accepted).
  long long integer() const;
  /// Whether the number was written as an integer (no fraction or exponent) within long long.
  bool integral() const { return is_number() && d_->integral(v_); }
  std::string string() const;
  /// [x, y] (exactly `dim` finite numbers).
  Eigen::VectorXd vector(int dim) const;
  Eigen::Vector2d vec2() const;
  Eigen::Vector3d vec3() const;
  /// An array of at least `min_count` points of `dim` numbers each.
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> points(int dim, std::size_t min_count) const;

private:
  const Document* d_;
  std::uint32_t v_;
  const std::string* file_;
};

/// JSON array [[x, y], ...] of a point list.
ojson to_json(const Points2& p);
ojson to_json(const Points3& p);
ojson to_json(const Eigen::VectorXd& v);

}  // namespace hrmplan::detail::json_io
