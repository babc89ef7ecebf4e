// Private JSON helpers shared by the scene and plan readers/writers.
#include "detail/json_io.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <system_error>

#include <unistd.h>

namespace hrmplan::detail::json_io {

namespace {
/// The text of an errno value. std::strerror may share a static buffer between threads;
/// std::generic_category().message() gives the same text without shared state.
std::string errno_text(int e) { return std::generic_category().message(e); }
}  // namespace

std::string fmt(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[40];
  if (v == std::floor(v) && std::abs(v) < 1e15) {
    std::snprintf(buf, sizeof buf, "%.0f", v);
    return buf;
  }
  for (int prec = 1; prec <= 17; ++prec) {
    std::snprintf(buf, sizeof buf, "%.*g", prec, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

std::string type_name(const json& j) {
  switch (j.type()) {
    case json::value_t::object: return "object";
    case json::value_t::array: return "array";
    case json::value_t::string: return "string";
    case json::value_t::boolean: return "boolean";
    case json::value_t::null: return "null";
    case json::value_t::number_integer:
    case json::value_t::number_unsigned:
    case json::value_t::number_float: return "number";
    default: return "unsupported value";
  }
}

void fail(const std::string& file, const std::string& path, const std::string& message) {
  if (path.empty()) raise<FormatError>(file, ": ", message);
  raise<FormatError>(file, ": ", path, ": ", message);
}

json parse_text(const std::string& text, const std::string& file) {
  try {
    return json::parse(text);
  } catch (const json::parse_error& e) {
    // Turn the byte offset into line and column; nlohmann's message repeats its own position.
    std::size_t byte = e.byte > 0 ? e.byte - 1 : 0;
    byte = std::min(byte, text.size());
    std::size_t line = 1, col = 1;
    for (std::size_t i = 0; i < byte; ++i) {
      if (text[i] == '\n') {
        ++line;
        col = 1;
      } else {
        ++col;
      }
    }
    std::string what = e.what();
    const auto p = what.find("syntax error");
    if (p != std::string::npos) what = what.substr(p);
    raise<FormatError>(file, ": invalid JSON at line ", line, ", column ", col, ": ", what,
                       " (NaN and Infinity are not JSON numbers)");
  } catch (const json::out_of_range& e) {
    // A literal beyond the double range (e.g. 1e999) would be infinite: name where it is.
    std::string what = e.what();
    const auto q0 = what.find('\'');
    const auto q1 = q0 == std::string::npos ? q0 : what.find('\'', q0 + 1);
    if (q1 != std::string::npos) {
      const std::string token = what.substr(q0 + 1, q1 - q0 - 1);
      const auto at = text.find(token);
      std::size_t line = 1, col = 1;
      for (std::size_t i = 0; i < at && i < text.size(); ++i) {
        if (text[i] == '\n') {
          ++line;
          col = 1;
        } else {
          ++col;
        }
      }
      raise<FormatError>(file, ": number ", token, " at line ", line, ", column ", col,
                         " is not finite as a double (numbers must be finite)");
    }
    raise<FormatError>(file, ": ", what);
  } catch (const json::exception& e) {
    raise<FormatError>(file, ": invalid JSON: ", e.what());
  }
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) raise<FormatError>(path, ": cannot open file: ", errno_text(errno));
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) raise<FormatError>(path, ": cannot read file");
  return ss.str();
}

void atomic_write(const std::string& path, const std::string& text) {
  namespace fs = std::filesystem;
  const fs::path target(path);
  if (target.filename().empty()) raise<InvalidArgument>("cannot write '", path, "': not a file name");
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  std::random_device rd;
  const fs::path tmp = dir / ("." + target.filename().string() + ".tmp-" + std::to_string(::getpid()) + "-" +
                              std::to_string(rd()));
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) raise<Error>("cannot write '", path, "': ", errno_text(errno));
  bool ok = std::fwrite(text.data(), 1, text.size(), f) == text.size();
  ok = (std::fflush(f) == 0) && ok;
  ok = (::fsync(::fileno(f)) == 0) && ok;
  const int err = errno;
  ok = (std::fclose(f) == 0) && ok;
  std::error_code ec;
  if (!ok) {
    fs::remove(tmp, ec);
    raise<Error>("cannot write '", path, "': ", errno_text(err));
  }
  fs::rename(tmp, target, ec);
  if (ec) {
    std::error_code ec2;
    fs::remove(tmp, ec2);
    raise<Error>("cannot write '", path, "': ", ec.message());
  }
}

namespace {

bool is_number(const ojson& j) { return j.is_number(); }

bool inline_array(const ojson& j) {
  if (!j.is_array()) return false;
  for (const auto& e : j) {
    if (is_number(e)) continue;
    if (e.is_array() && std::all_of(e.begin(), e.end(), [](const ojson& x) { return x.is_number(); })) continue;
    return false;
  }
  return true;
}

void dump_into(const ojson& j, int indent, std::string& out) {
  const std::string pad(std::size_t(indent) * 2, ' ');
  const std::string pad_in(std::size_t(indent + 1) * 2, ' ');
  if (j.is_object()) {
    if (j.empty()) {
      out += "{}";
      return;
    }
    out += "{\n";
    bool first = true;
    for (auto it = j.begin(); it != j.end(); ++it) {
      if (!first) out += ",\n";
      first = false;
      out += pad_in + ojson(it.key()).dump() + ": ";
      dump_into(it.value(), indent + 1, out);
    }
    out += "\n" + pad + "}";
  } else if (j.is_array() && !inline_array(j)) {
    if (j.empty()) {
      out += "[]";
      return;
    }
    out += "[\n";
    bool first = true;
    for (const auto& e : j) {
      if (!first) out += ",\n";
      first = false;
      out += pad_in;
      dump_into(e, indent + 1, out);
    }
    out += "\n" + pad + "]";
  } else if (j.is_array()) {
    out += "[";
    bool first = true;
    for (const auto& e : j) {
      if (!first) out += ", ";
      first = false;
      dump_into(e, indent + 1, out);
    }
    out += "]";
  } else {
    out += j.dump();
  }
}

}  // namespace

std::string dump(const ojson& j) {
  std::string out;
  dump_into(j, 0, out);
  out += "\n";
  return out;
}

void Node::expect_object() const {
  if (!j_->is_object()) fail("expected an object, got " + type_name(*j_));
}

void Node::expect_array() const {
  if (!j_->is_array()) fail("expected an array, got " + type_name(*j_));
}

bool Node::has(const std::string& key) const {
  expect_object();
  auto it = j_->find(key);
  return it != j_->end() && !it->is_null();
}

Node Node::at(const std::string& key) const {
  expect_object();
  auto it = j_->find(key);
  if (it == j_->end() || it->is_null()) json_io::fail(*file_, child_path(key), "required key is missing");
  return Node(*it, *file_, child_path(key));
}

std::optional<Node> Node::get(const std::string& key) const {
  expect_object();
  auto it = j_->find(key);
  if (it == j_->end() || it->is_null()) return std::nullopt;
  return Node(*it, *file_, child_path(key));
}

Node Node::operator[](std::size_t i) const {
  expect_array();
  return Node((*j_)[i], *file_, index_path(i));
}

std::size_t Node::size() const {
  expect_array();
  return j_->size();
}

double Node::number() const {
  if (!j_->is_number()) fail("expected a number, got " + type_name(*j_));
  const double v = j_->get<double>();
  if (!std::isfinite(v)) fail("must be a finite number, got " + fmt(v));
  return v;
}

long long Node::integer() const {
  if (j_->is_number_integer()) return j_->get<long long>();
  const double v = number();
  if (v != std::floor(v) || std::abs(v) > 9e15) fail("expected an integer, got " + fmt(v));
  return static_cast<long long>(v);
}

std::string Node::string() const {
  if (!j_->is_string()) fail("expected a string, got " + type_name(*j_));
  return j_->get<std::string>();
}

Eigen::VectorXd Node::vector(int dim) const {
  if (!j_->is_array()) fail("expected a point [" + std::string(dim == 3 ? "x, y, z" : "x, y") + "], got " + type_name(*j_));
  if (j_->size() != std::size_t(dim))
    fail("expected " + std::to_string(dim) + " numbers, got " + std::to_string(j_->size()));
  Eigen::VectorXd v(dim);
  for (int k = 0; k < dim; ++k) v[k] = (*this)[std::size_t(k)].number();
  return v;
}

Eigen::Vector2d Node::vec2() const { return vector(2); }
Eigen::Vector3d Node::vec3() const { return vector(3); }

Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> Node::points(int dim, std::size_t min_count) const {
  if (!j_->is_array()) fail("expected an array of points, got " + type_name(*j_));
  if (j_->size() < min_count)
    fail("needs at least " + std::to_string(min_count) + " points, got " + std::to_string(j_->size()));
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> out(Eigen::Index(j_->size()), dim);
  for (std::size_t i = 0; i < j_->size(); ++i) out.row(Eigen::Index(i)) = (*this)[i].vector(dim).transpose();
  return out;
}

ojson to_json(const Points2& p) {
  ojson a = ojson::array();
  for (Eigen::Index i = 0; i < p.rows(); ++i) a.push_back({p(i, 0), p(i, 1)});
  return a;
}

ojson to_json(const Points3& p) {
  ojson a = ojson::array();
  for (Eigen::Index i = 0; i < p.rows(); ++i) a.push_back({p(i, 0), p(i, 1), p(i, 2)});
  return a;
}

ojson to_json(const Eigen::VectorXd& v) {
  ojson a = ojson::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(v[i]);
  return a;
}

}  // namespace hrmplan::detail::json_io
