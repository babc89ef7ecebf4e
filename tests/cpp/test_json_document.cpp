// The readers' JSON parser (src/io/detail/json_document.hpp) against nlohmann::json and strtod:
// the same values on random documents and numbers, the same verdict on random corruptions.
#include <catch2/catch.hpp>

#include "../../src/io/detail/json_document.hpp"
#include "hrmplan/core/error.hpp"

#include <nlohmann/json.hpp>

#include <clocale>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>

using hrmplan::FormatError;
using hrmplan::detail::json_io::Document;
using hrmplan::detail::json_io::Kind;
using nlohmann::json;

namespace {

std::string message_of(const std::string& text) {
  try {
    Document d(text, "t.json");
  } catch (const FormatError& e) {
    return e.what();
  }
  return "";
}

std::string random_string(std::mt19937_64& rng) {
  std::string s;
  const int n = int(rng() % 8);
  for (int i = 0; i < n; ++i) {
    std::uint32_t cp = 0;
    switch (rng() % 5) {
      case 0: cp = std::uint32_t(rng() % 0x20); break;           // control characters (escaped)
      case 1: cp = std::uint32_t(0x20 + rng() % 0x5F); break;    // ASCII, quotes and backslashes included
      case 2: cp = std::uint32_t(0x80 + rng() % 0x780); break;   // two bytes
      case 3: cp = std::uint32_t(0xE000 + rng() % 0x2000); break;  // three bytes, above the surrogates
      default: cp = std::uint32_t(0x10000 + rng() % 0xFFFFF); break;  // astral (a surrogate pair escaped)
    }
    if (cp < 0x80) {
      s += char(cp);
    } else if (cp < 0x800) {
      s += char(0xC0 | (cp >> 6));
      s += char(0x80 | (cp & 0x3F));
    } else if (cp < 0x10000) {
      s += char(0xE0 | (cp >> 12));
      s += char(0x80 | ((cp >> 6) & 0x3F));
      s += char(0x80 | (cp & 0x3F));
    } else {
      s += char(0xF0 | (cp >> 18));
      s += char(0x80 | ((cp >> 12) & 0x3F));
      s += char(0x80 | ((cp >> 6) & 0x3F));
      s += char(0x80 | (cp & 0x3F));
    }
  }
  return s;
}

double random_double(std::mt19937_64& rng) {
  switch (rng() % 4) {
    case 0: return std::ldexp(double(rng() >> 11), int(rng() % 2000) - 1100);  // any exponent, subnormals too
    case 1: return std::uniform_real_distribution<double>(-1e3, 1e3)(rng);
    case 2: return double(std::int64_t(rng() % 2000001) - 1000000) / 8.0;
    default: {
      double x;
      std::uint64_t bits = rng();
      std::memcpy(&x, &bits, sizeof x);
      return std::isfinite(x) ? x : 1.5;
    }
  }
}

json random_value(std::mt19937_64& rng, int depth) {
  const int pick = int(rng() % (depth > 4 ? 5 : 7));
  switch (pick) {
    case 0: return nullptr;
    case 1: return bool(rng() & 1);
    case 2: return std::int64_t(rng());
    case 3: return random_double(rng);
    case 4: return random_string(rng);
    case 5: {
      json a = json::array();
      const int n = int(rng() % 6);
      for (int i = 0; i < n; ++i) a.push_back(random_value(rng, depth + 1));
      return a;
    }
    default: {
      json o = json::object();
      const int n = int(rng() % 6);
      for (int i = 0; i < n; ++i) o[random_string(rng) + std::to_string(i)] = random_value(rng, depth + 1);
      return o;
    }
  }
}

// Whether value v of d equals j exactly (numbers bit for bit, keys as a set).
bool same(const Document& d, std::uint32_t v, const json& j) {
  switch (j.type()) {
    case json::value_t::null: return d.kind(v) == Kind::null;
    case json::value_t::boolean: return d.kind(v) == Kind::boolean && d.boolean(v) == j.get<bool>();
    case json::value_t::number_integer:
      return d.kind(v) == Kind::number && d.integral(v) && d.integer(v) == j.get<std::int64_t>() &&
             d.number(v) == double(j.get<std::int64_t>());
    case json::value_t::number_unsigned:
      return d.kind(v) == Kind::number && d.number(v) == j.get<double>();
    case json::value_t::number_float: {
      if (d.kind(v) != Kind::number) return false;
      const double a = d.number(v), b = j.get<double>();
      return std::memcmp(&a, &b, sizeof a) == 0 || (a == 0 && b == 0);
    }
    case json::value_t::string: return d.kind(v) == Kind::string && d.string(v) == j.get<std::string>();
    case json::value_t::array: {
      if (d.kind(v) != Kind::array || d.size(v) != j.size()) return false;
      for (std::uint32_t i = 0; i < d.size(v); ++i)
        if (!same(d, d.element(v, i), j[i])) return false;
      return true;
    }
    case json::value_t::object: {
      if (d.kind(v) != Kind::object || d.size(v) != j.size()) return false;
      for (auto it = j.begin(); it != j.end(); ++it) {
        const std::uint32_t m = d.find(v, it.key());
        if (m == Document::kNone || !same(d, m, it.value())) return false;
      }
      return true;
    }
    default: return false;
  }
}

bool nlohmann_accepts(const std::string& t) {
  try {
    const json j = json::parse(t);
    (void)j;
    return true;
  } catch (const json::exception&) {
    return false;
  }
}

}  // namespace

TEST_CASE("JSON document: random documents read as nlohmann reads them", "[io][json]") {
  std::mt19937_64 rng(20261224);
  for (int trial = 0; trial < 3000; ++trial) {
    const json j = random_value(rng, 0);
    // Compact and indented, raw UTF-8 and \u escapes (astral characters as surrogate pairs).
    const std::string text = j.dump(int(trial % 3) - 1, ' ', trial % 2 == 0);
    const Document d(text, "t.json");
    INFO(text);
    REQUIRE(same(d, d.root(), j));
  }
}

TEST_CASE("JSON document: numbers are correctly rounded (against strtod)", "[io][json]") {
  REQUIRE(std::string(std::setlocale(LC_NUMERIC, nullptr)) == "C");
  std::mt19937_64 rng(7);
  int finite = 0, overflow = 0, underflow = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    std::string s = rng() % 3 == 0 ? "-" : "";
    const int int_digits = int(rng() % 20);
    if (int_digits == 0) {
      s += "0";
    } else {
      s += char('1' + rng() % 9);
      for (int i = 1; i < int_digits; ++i) s += char('0' + rng() % 10);
    }
    if (rng() % 2) {
      s += ".";
      const int frac = 1 + int(rng() % 25);
      for (int i = 0; i < frac; ++i) s += char('0' + rng() % 10);
    }
    if (rng() % 2) {
      s += rng() % 2 ? "e" : "E";
      if (rng() % 2) s += rng() % 2 ? "-" : "+";
      s += std::to_string(rng() % 420);
    }
    const double expect = std::strtod(s.c_str(), nullptr);
    INFO(s);
    if (std::isinf(expect)) {
      ++overflow;
      CHECK_THAT(message_of("[" + s + "]"), Catch::Contains("number " + s + " at line 1, column 2 is not finite"));
      continue;
    }
    if (expect == 0 && s.find_first_of("123456789") < s.find_first_of("eE")) ++underflow;
    ++finite;
    const Document d("[" + s + "]", "t.json");
    const double got = d.number(d.element(d.root(), 0));
    REQUIRE(std::memcmp(&got, &expect, sizeof got) == 0);
  }
  // The mix reaches all three outcomes.
  CHECK(finite > 10000);
  CHECK(overflow > 100);
  CHECK(underflow > 100);
}

TEST_CASE("JSON document: corrupted texts are refused exactly when nlohmann refuses them", "[io][json]") {
  std::mt19937_64 rng(99);
  const std::string alphabet = "{}[],:\"\\ -+.eE0123456789tfnrul\x01\x80\xC3\xA9\xED\xA0";
  int refused = 0, duplicates = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    std::string t = random_value(rng, 2).dump(rng() % 2 ? -1 : 1);
    const int edits = 1 + int(rng() % 3);
    for (int e = 0; e < edits; ++e) {
      const std::size_t at = t.empty() ? 0 : std::size_t(rng() % (t.size() + 1));
      const char c = alphabet[rng() % alphabet.size()];
      switch (rng() % 3) {
        case 0: t.insert(t.begin() + std::ptrdiff_t(at), c); break;
        case 1:
          if (at < t.size()) t.erase(at, 1);
          break;
        default:
          if (at < t.size()) t[at] = c;
      }
    }
    const std::string ours = message_of(t);
    INFO(t);
    INFO(ours);
    if (ours.find("duplicate key") != std::string::npos) {
      ++duplicates;  // nlohmann keeps the last value; this reader refuses the ambiguity
      continue;
    }
    REQUIRE(ours.empty() == nlohmann_accepts(t));
    if (!ours.empty()) {
      ++refused;
      CHECK_THAT(ours, Catch::StartsWith("[hrmplan] t.json: invalid JSON at line ") ||
                           (Catch::StartsWith("[hrmplan] t.json: number ") && Catch::Contains(" is not finite")));
    }
  }
  CHECK(refused > 5000);
}

TEST_CASE("JSON document: messages name the line, the column and the problem", "[io][json]") {
  CHECK(message_of("") == "[hrmplan] t.json: invalid JSON at line 1, column 1: unexpected end of input, expected a value");
  CHECK_THAT(message_of("{\n  \"a\": [1, NaN]\n}"),
             Catch::Contains("line 2, column 12") && Catch::Contains("NaN and Infinity are not JSON numbers"));
  CHECK_THAT(message_of("[1, 2,]"), Catch::Contains("line 1, column 7"));
  CHECK_THAT(message_of("{\"a\": 1,\n \"a\": 2}"), Catch::Contains("line 2, column 2: duplicate key \"a\""));
  CHECK_THAT(message_of("[\"\\ud800x\"]"), Catch::Contains("high surrogate"));
  CHECK_THAT(message_of("[\"\\udc00\"]"), Catch::Contains("lone low surrogate"));
  CHECK_THAT(message_of("[\"a\x01\"]"), Catch::Contains("control character U+0001"));
  CHECK_THAT(message_of("[\"\xC3\"]"), Catch::Contains("invalid UTF-8"));
  CHECK_THAT(message_of("[1] x"), Catch::Contains("after the top-level value"));
  CHECK_THAT(message_of("[-1e400]"), Catch::Contains("number -1e400 at line 1, column 2 is not finite"));
  // Nesting: 512 levels are read, 513 are refused with a message (not a stack overflow).
  CHECK(message_of(std::string(512, '[') + std::string(512, ']')).empty());
  CHECK_THAT(message_of(std::string(513, '[') + std::string(513, ']')), Catch::Contains("nested deeper than 512"));
  CHECK_THAT(message_of(std::string(100000, '[')), Catch::Contains("nested deeper than 512"));
  // A byte order mark is skipped; numbers too small for a double read as zero, with their sign.
  const Document d("\xEF\xBB\xBF[1e-400, -1e-400, 4.9e-324]", "t.json");
  CHECK(d.number(d.element(0, 0)) == 0.0);
  CHECK(std::signbit(d.number(d.element(0, 1))));
  CHECK(d.number(d.element(0, 2)) == std::strtod("4.9e-324", nullptr));
}

TEST_CASE("JSON document: key paths are spelled from the parents", "[io][json]") {
  const Document d(R"({"obstacles": [{"type": "circle"}, {"points": [[1, 2], [3, {"x": [5]}]]}]})", "t.json");
  const std::uint32_t obstacles = d.find(d.root(), "obstacles");
  const std::uint32_t second = d.element(obstacles, 1);
  const std::uint32_t x = d.find(d.element(d.element(d.find(second, "points"), 1), 1), "x");
  CHECK(d.path(d.root()).empty());
  CHECK(d.path(second) == "obstacles[1]");
  CHECK(d.path(d.element(x, 0)) == "obstacles[1].points[1][1].x[0]");
  CHECK(d.find(second, "type") == Document::kNone);
}
