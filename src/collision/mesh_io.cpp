// STL (ASCII / binary) and Wavefront OBJ triangle-mesh readers for the scene's `mesh` obstacles.
#include "hrmplan/collision/swept_volume3.hpp"
#include "hrmplan/core/error.hpp"

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace hrmplan {
namespace {

[[noreturn]] void fail(const std::string& path, const std::string& where, const std::string& what) {
  detail::raise<FormatError>(path, where.empty() ? "" : ": ", where, ": ", what);
}

struct Builder {
  std::vector<Eigen::Vector3d> v;
  std::vector<std::array<int, 3>> t;
  std::map<std::array<double, 3>, int> index;  // exact-coordinate vertex merge (STL)

  int vertex(const Eigen::Vector3d& p) {
    const std::array<double, 3> key{p.x(), p.y(), p.z()};
    auto it = index.find(key);
    if (it != index.end()) return it->second;
    v.push_back(p);
    index.emplace(key, int(v.size()) - 1);
    return int(v.size()) - 1;
  }
  TriangleMesh finish(const std::string& path) const {
    if (t.empty()) fail(path, "", "expected at least one triangle, got none");
    TriangleMesh m;
    m.vertices.resize(Eigen::Index(v.size()), 3);
    for (size_t i = 0; i < v.size(); ++i) m.vertices.row(Eigen::Index(i)) = v[i].transpose();
    m.triangles.resize(Eigen::Index(t.size()), 3);
    for (size_t i = 0; i < t.size(); ++i)
      for (int k = 0; k < 3; ++k) m.triangles(Eigen::Index(i), k) = t[i][size_t(k)];
    return m;
  }
};

bool finite3(const Eigen::Vector3d& p) { return std::isfinite(p.x()) && std::isfinite(p.y()) && std::isfinite(p.z()); }

TriangleMesh read_stl_binary(const std::string& path, const std::string& bytes) {
  std::uint32_t n = 0;
  std::memcpy(&n, bytes.data() + 80, 4);
  if (bytes.size() != 84 + 50 * std::size_t(n))
    fail(path, "", "binary STL with " + std::to_string(n) + " triangles must be " + std::to_string(84 + 50 * std::size_t(n)) +
                       " bytes, got " + std::to_string(bytes.size()));
  Builder b;
  for (std::uint32_t i = 0; i < n; ++i) {
    const char* rec = bytes.data() + 84 + 50 * std::size_t(i);
    std::array<int, 3> tri{};
    for (int k = 0; k < 3; ++k) {
      float f[3];
      std::memcpy(f, rec + 12 + 12 * k, 12);
      const Eigen::Vector3d p(f[0], f[1], f[2]);
      if (!finite3(p)) fail(path, "triangle " + std::to_string(i), "vertex " + std::to_string(k) + " is not finite");
      tri[size_t(k)] = b.vertex(p);
    }
    b.t.push_back(tri);
  }
  return b.finish(path);
}

TriangleMesh read_stl_ascii(const std::string& path, const std::string& text) {
  std::istringstream in(text);
  std::string line;
  Builder b;
  std::vector<int> face;
  int lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    std::istringstream ls(line);
    std::string word;
    if (!(ls >> word)) continue;
    if (word == "vertex") {
      Eigen::Vector3d p;
      if (!(ls >> p.x() >> p.y() >> p.z()) || !finite3(p))
        fail(path, "line " + std::to_string(lineno), "expected `vertex x y z` with 3 finite numbers, got `" + line + "`");
      face.push_back(b.vertex(p));
    } else if (word == "endloop") {
      if (face.size() != 3)
        fail(path, "line " + std::to_string(lineno), "expected 3 vertices per facet, got " + std::to_string(face.size()));
      b.t.push_back({face[0], face[1], face[2]});
      face.clear();
    } else if (word == "outer" || word == "facet") {
      face.clear();
    }
  }
  return b.finish(path);
}

TriangleMesh read_obj(const std::string& path, const std::string& text) {
  std::istringstream in(text);
  std::string line;
  Builder b;
  int lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    std::istringstream ls(line);
    std::string word;
    if (!(ls >> word)) continue;
    const std::string where = "line " + std::to_string(lineno);
    if (word == "v") {
      Eigen::Vector3d p;
      if (!(ls >> p.x() >> p.y() >> p.z()) || !finite3(p))
        fail(path, where, "expected `v x y z` with 3 finite numbers, got `" + line + "`");
      b.v.push_back(p);  // OBJ vertices are indexed as written: no merging
    } else if (word == "f") {
      std::vector<int> idx;
      std::string tok;
      while (ls >> tok) {
        long k = 0;
        try {
          k = std::stol(tok.substr(0, tok.find('/')));
        } catch (const std::exception&) {
          fail(path, where, "expected a vertex index, got `" + tok + "`");
        }
        const long nv = long(b.v.size());
        const long i = k > 0 ? k - 1 : nv + k;  // negative indices count back from the last vertex
        if (k == 0 || i < 0 || i >= nv)
          fail(path, where, "vertex index " + std::to_string(k) + " out of range (1.." + std::to_string(nv) + ")");
        idx.push_back(int(i));
      }
      if (idx.size() < 3) fail(path, where, "expected a face with >= 3 vertices, got " + std::to_string(idx.size()));
      for (size_t j = 1; j + 1 < idx.size(); ++j) b.t.push_back({idx[0], idx[j], idx[j + 1]});
    }
  }
  return b.finish(path);
}

}  // namespace

TriangleMesh read_mesh(const std::string& path) {
  auto ends_with = [&](const char* ext) {
    const size_t n = std::strlen(ext);
    if (path.size() < n) return false;
    for (size_t i = 0; i < n; ++i)
      if (std::tolower(static_cast<unsigned char>(path[path.size() - n + i])) != ext[i]) return false;
    return true;
  };
  const bool obj = ends_with(".obj");
  if (!obj && !ends_with(".stl")) detail::raise<FormatError>(path, ": expected a .stl or .obj mesh file");
  std::ifstream f(path, std::ios::binary);
  if (!f) detail::raise<FormatError>(path, ": cannot open mesh file");
  std::ostringstream ss;
  ss << f.rdbuf();
  const std::string bytes = ss.str();
  if (obj) return read_obj(path, bytes);
  {
    // A binary STL may also start with "solid"; its size settles it.
    if (bytes.size() >= 84) {
      std::uint32_t n = 0;
      std::memcpy(&n, bytes.data() + 80, 4);
      if (bytes.size() == 84 + 50 * std::size_t(n)) return read_stl_binary(path, bytes);
    }
    if (bytes.compare(0, 5, "solid") == 0) return read_stl_ascii(path, bytes);
    if (bytes.size() < 84) fail(path, "", "too short for a binary STL (" + std::to_string(bytes.size()) + " bytes)");
    return read_stl_binary(path, bytes);
  }
}

}  // namespace hrmplan
