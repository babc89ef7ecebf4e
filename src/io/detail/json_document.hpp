#pragma once
// A parsed JSON text held in flat arrays (private to the readers; never installed).
//
// The readers' files can be big (a CAD outline of 10^5 points, a 1 kHz trajectory of 10^5
// samples), so the parse is one pass with std::from_chars for numbers and no allocation per
// value: every value is an entry of `values`, arrays and objects refer to contiguous runs of
// `items` / `members`, strings to runs of `chars`. Each value knows its parent and its slot in
// it, so a key path ("obstacles[3].points[12][0]") is only spelled out when an error needs it.
//
// Strict RFC 8259: no comments, no trailing commas, no NaN or Infinity, UTF-8 checked in
// strings, at most kMaxDepth nested arrays and objects, duplicate keys refused (a contract file
// with two values for one key would be read as either). A number beyond the double range is an
// error; one too small for a double reads as 0.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace hrmplan::detail::json_io {

enum class Kind : std::uint8_t { null, boolean, number, string, array, object };

class Document {
public:
  static constexpr int kMaxDepth = 512;
  static constexpr std::uint32_t kNone = 0xffffffffu;

  /// Parses `text`; a syntax error throws FormatError "file: invalid JSON at line L, column C: ...".
  Document(std::string_view text, const std::string& file);

  std::uint32_t root() const { return 0; }
  Kind kind(std::uint32_t v) const { return values_[v].kind; }
  bool boolean(std::uint32_t v) const { return values_[v].integer != 0; }
  double number(std::uint32_t v) const { return values_[v].number; }
  /// A number written without fraction or exponent that fits a long long.
  bool integral(std::uint32_t v) const { return values_[v].integral; }
  long long integer(std::uint32_t v) const { return values_[v].integer; }
  std::string_view string(std::uint32_t v) const { return {chars_.data() + values_[v].first, values_[v].count}; }

  /// Elements of an array, members of an object.
  std::uint32_t size(std::uint32_t v) const { return values_[v].count; }
  std::uint32_t element(std::uint32_t v, std::uint32_t i) const { return items_[values_[v].first + i]; }
  std::string_view key(std::uint32_t v, std::uint32_t i) const {
    const Member& m = members_[values_[v].first + i];
    return {chars_.data() + m.key, m.key_size};
  }
  std::uint32_t member(std::uint32_t v, std::uint32_t i) const { return members_[values_[v].first + i].value; }
  /// The member of object v with this key, or kNone.
  std::uint32_t find(std::uint32_t v, std::string_view key) const;

  /// The key path from the root to v: "a.b[3].c" ("" for the root).
  std::string path(std::uint32_t v) const;

private:
  struct Value {
    double number = 0;
    long long integer = 0;        // also a boolean's value
    std::uint32_t parent = kNone;  // containing array or object
    std::uint32_t slot = 0;        // index in the parent's elements or members
    std::uint32_t first = 0;       // array: into items_; object: into members_; string: into chars_
    std::uint32_t count = 0;       // elements, members or string bytes
    Kind kind = Kind::null;
    bool integral = false;
  };
  struct Member {
    std::uint32_t key, key_size, value;
  };

  friend class Parser;
  std::vector<Value> values_;
  std::vector<std::uint32_t> items_;
  std::vector<Member> members_;
  std::string chars_;
};

}  // namespace hrmplan::detail::json_io
