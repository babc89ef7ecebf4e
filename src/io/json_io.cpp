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

std::string type_name(Kind k) {
  switch (k) {
    case Kind::object: return "object";
    case Kind::array: return "array";
    case Kind::string: return "string";
    case Kind::boolean: return "boolean";
    case Kind::null: return "null";
    case Kind::number: return "number";
  }
  return "unsupported value";
}

void fail(const std::string& file, const std::string& path, const std::string& message) {
  if (path.empty()) raise<FormatError>(file, ": ", message);
  raise<FormatError>(file, ": ", path, ": ", message);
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
  if (!is_object()) fail("expected an object, got " + type_name(kind()));
}

void Node::expect_array() const {
  if (!is_array()) fail("expected an array, got " + type_name(kind()));
}

bool Node::has(const std::string& key) const {
  expect_object();
  const std::uint32_t v = d_->find(v_, key);
  return v != Document::kNone && d_->kind(v) != Kind::null;
}

Node Node::at(const std::string& key) const {
  expect_object();
  const std::uint32_t v = d_->find(v_, key);
  if (v == Document::kNone || d_->kind(v) == Kind::null) json_io::fail(*file_, child_path(key), "required key is missing");
  return Node(*d_, v, *file_);
}

std::optional<Node> Node::get(const std::string& key) const {
  expect_object();
  const std::uint32_t v = d_->find(v_, key);
  if (v == Document::kNone || d_->kind(v) == Kind::null) return std::nullopt;
  return Node(*d_, v, *file_);
}

std::optional<Node> Node::find(const std::string& key) const {
  expect_object();
  const std::uint32_t v = d_->find(v_, key);
  if (v == Document::kNone) return std::nullopt;
  return Node(*d_, v, *file_);
}

Node Node::operator[](std::size_t i) const {
  expect_array();
  if (i >= d_->size(v_))
    fail("index " + std::to_string(i) + " is past the end (" + std::to_string(d_->size(v_)) + " elements)");
  return Node(*d_, d_->element(v_, std::uint32_t(i)), *file_);
}

std::size_t Node::size() const {
  expect_array();
  return d_->size(v_);
}

std::size_t Node::member_count() const {
  expect_object();
  return d_->size(v_);
}

double Node::number() const {
  if (!is_number()) fail("expected a number, got " + type_name(kind()));
  return d_->number(v_);  // finite: the parser refuses numbers beyond the double range
}

long long Node::integer() const {
  if (integral()) return d_->integer(v_);
  const double v = number();
  if (v != std::floor(v) || std::abs(v) > 9e15) fail("expected an integer, got " + fmt(v));
  return static_cast<long long>(v);
}

std::string Node::string() const {
  if (kind() != Kind::string) fail("expected a string, got " + type_name(kind()));
  return std::string(d_->string(v_));
}

Eigen::VectorXd Node::vector(int dim) const {
  if (!is_array()) fail("expected a point [" + std::string(dim == 3 ? "x, y, z" : "x, y") + "], got " + type_name(kind()));
  if (d_->size(v_) != std::uint32_t(dim))
    fail("expected " + std::to_string(dim) + " numbers, got " + std::to_string(d_->size(v_)));
  Eigen::VectorXd v(dim);
  for (int k = 0; k < dim; ++k) v[k] = (*this)[std::size_t(k)].number();
  return v;
}

Eigen::Vector2d Node::vec2() const { return vector(2); }
Eigen::Vector3d Node::vec3() const { return vector(3); }

Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> Node::points(int dim, std::size_t min_count) const {
  if (!is_array()) fail("expected an array of points, got " + type_name(kind()));
  const std::size_t n = d_->size(v_);
  if (n < min_count) fail("needs at least " + std::to_string(min_count) + " points, got " + std::to_string(n));
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> out(Eigen::Index(n), dim);
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t p = d_->element(v_, std::uint32_t(i));
    // The common case reads the numbers directly; anything else goes the checked way for its message.
    bool plain = d_->kind(p) == Kind::array && d_->size(p) == std::uint32_t(dim);
    for (int k = 0; plain && k < dim; ++k) {
      const std::uint32_t x = d_->element(p, std::uint32_t(k));
      plain = d_->kind(x) == Kind::number;
      if (plain) out(Eigen::Index(i), k) = d_->number(x);
    }
    if (!plain) out.row(Eigen::Index(i)) = (*this)[i].vector(dim).transpose();
  }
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
