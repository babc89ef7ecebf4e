// The readers' JSON parser (see detail/json_document.hpp): one pass, flat arrays, exact numbers.
#include "detail/json_document.hpp"

#include "hrmplan/core/error.hpp"

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <system_error>

namespace hrmplan::detail::json_io {

namespace {

bool is_digit(char c) { return c >= '0' && c <= '9'; }

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

void append_utf8(std::string& out, std::uint32_t cp) {
  if (cp < 0x80) {
    out += char(cp);
  } else if (cp < 0x800) {
    out += char(0xC0 | (cp >> 6));
    out += char(0x80 | (cp & 0x3F));
  } else if (cp < 0x10000) {
    out += char(0xE0 | (cp >> 12));
    out += char(0x80 | ((cp >> 6) & 0x3F));
    out += char(0x80 | (cp & 0x3F));
  } else {
    out += char(0xF0 | (cp >> 18));
    out += char(0x80 | ((cp >> 12) & 0x3F));
    out += char(0x80 | ((cp >> 6) & 0x3F));
    out += char(0x80 | (cp & 0x3F));
  }
}

// Length of the well-formed UTF-8 sequence at s[0..n) (Unicode Table 3-7), 0 when ill-formed.
std::size_t utf8_sequence(const unsigned char* s, std::size_t n) {
  const unsigned c = s[0];
  auto cont = [&](std::size_t i, unsigned lo = 0x80, unsigned hi = 0xBF) { return i < n && s[i] >= lo && s[i] <= hi; };
  if (c >= 0xC2 && c <= 0xDF) return cont(1) ? 2 : 0;
  if (c == 0xE0) return cont(1, 0xA0) && cont(2) ? 3 : 0;
  if ((c >= 0xE1 && c <= 0xEC) || c == 0xEE || c == 0xEF) return cont(1) && cont(2) ? 3 : 0;
  if (c == 0xED) return cont(1, 0x80, 0x9F) && cont(2) ? 3 : 0;
  if (c == 0xF0) return cont(1, 0x90) && cont(2) && cont(3) ? 4 : 0;
  if (c >= 0xF1 && c <= 0xF3) return cont(1) && cont(2) && cont(3) ? 4 : 0;
  if (c == 0xF4) return cont(1, 0x80, 0x8F) && cont(2) && cont(3) ? 4 : 0;
  return 0;
}

}  // namespace

class Parser {
public:
  Parser(std::string_view text, const std::string& file, Document& doc) : t_(text), file_(file), d_(doc) {}

  void run() {
    if (t_.size() >= Document::kNone) fail_at(0, "the text is larger than 4 GiB");
    if (t_.substr(0, 3) == "\xEF\xBB\xBF") p_ = 3;  // a UTF-8 byte order mark
    d_.values_.reserve(std::min<std::size_t>(t_.size() / 8 + 1, std::size_t(1) << 22));  // a guess, capped
    value(Document::kNone, 0, 0);
    skip_space();
    if (p_ < t_.size()) fail_at(p_, "unexpected " + describe(p_) + " after the top-level value");
  }

private:
  struct PendingMember {
    std::uint32_t key, key_size, value;
    std::size_t at;  // where the key starts, for a duplicate's message
  };

  [[noreturn]] void fail_at(std::size_t at, const std::string& what) const {
    const auto [line, col] = position(at);
    raise<FormatError>(file_, ": invalid JSON at line ", line, ", column ", col, ": ", what);
  }

  std::pair<std::size_t, std::size_t> position(std::size_t at) const {
    std::size_t line = 1, col = 1;
    for (std::size_t i = 0; i < at && i < t_.size(); ++i) {
      if (t_[i] == '\n') {
        ++line;
        col = 1;
      } else {
        ++col;
      }
    }
    return {line, col};
  }

  std::string describe(std::size_t at) const {
    if (at >= t_.size()) return "end of input";
    const unsigned char c = static_cast<unsigned char>(t_[at]);
    char buf[32];
    if (c >= 0x20 && c < 0x7F) {
      std::snprintf(buf, sizeof buf, "'%c'", char(c));
    } else {
      std::snprintf(buf, sizeof buf, "byte 0x%02X", c);
    }
    return buf;
  }

  void skip_space() {
    while (p_ < t_.size()) {
      const char c = t_[p_];
      if (c != ' ' && c != '\n' && c != '\r' && c != '\t') break;
      ++p_;
    }
  }

  std::uint32_t add(Kind kind, std::uint32_t parent, std::uint32_t slot) {
    Document::Value v;
    v.kind = kind;
    v.parent = parent;
    v.slot = slot;
    d_.values_.push_back(v);
    return std::uint32_t(d_.values_.size() - 1);
  }

  void value(std::uint32_t parent, std::uint32_t slot, int depth) {
    skip_space();
    if (p_ >= t_.size()) fail_at(p_, "unexpected end of input, expected a value");
    const char c = t_[p_];
    if (c == '{' || c == '[') {
      if (depth >= Document::kMaxDepth)
        fail_at(p_, "arrays and objects nested deeper than " + std::to_string(Document::kMaxDepth) + " levels");
      if (c == '{') {
        object(parent, slot, depth);
      } else {
        array(parent, slot, depth);
      }
    } else if (c == '"') {
      const std::uint32_t v = add(Kind::string, parent, slot);
      const auto [first, size] = string_body();
      d_.values_[v].first = first;
      d_.values_[v].count = size;
    } else if (c == '-' || is_digit(c)) {
      number(parent, slot);
    } else if (t_.compare(p_, 4, "true") == 0) {
      d_.values_[add(Kind::boolean, parent, slot)].integer = 1;
      p_ += 4;
    } else if (t_.compare(p_, 5, "false") == 0) {
      add(Kind::boolean, parent, slot);
      p_ += 5;
    } else if (t_.compare(p_, 4, "null") == 0) {
      add(Kind::null, parent, slot);
      p_ += 4;
    } else {
      std::string what = "unexpected " + describe(p_) + ", expected a value";
      if (c == 'N' || c == 'I' || c == 'n' || c == 'i' || c == '+') what += " (NaN and Infinity are not JSON numbers)";
      fail_at(p_, what);
    }
  }

  void array(std::uint32_t parent, std::uint32_t slot, int depth) {
    const std::uint32_t v = add(Kind::array, parent, slot);
    ++p_;
    const std::size_t base = items_.size();
    skip_space();
    if (p_ < t_.size() && t_[p_] == ']') {
      ++p_;
    } else {
      for (;;) {
        const std::uint32_t child = std::uint32_t(d_.values_.size());
        value(v, std::uint32_t(items_.size() - base), depth + 1);
        items_.push_back(child);
        skip_space();
        if (p_ < t_.size() && t_[p_] == ',') {
          ++p_;
          continue;
        }
        if (p_ < t_.size() && t_[p_] == ']') {
          ++p_;
          break;
        }
        fail_at(p_, "unexpected " + describe(p_) + ", expected ',' or ']' after an array element");
      }
    }
    d_.values_[v].first = std::uint32_t(d_.items_.size());
    d_.values_[v].count = std::uint32_t(items_.size() - base);
    d_.items_.insert(d_.items_.end(), items_.begin() + std::ptrdiff_t(base), items_.end());
    items_.resize(base);
  }

  void object(std::uint32_t parent, std::uint32_t slot, int depth) {
    const std::uint32_t v = add(Kind::object, parent, slot);
    ++p_;
    const std::size_t base = members_.size();
    skip_space();
    if (p_ < t_.size() && t_[p_] == '}') {
      ++p_;
    } else {
      for (;;) {
        skip_space();
        if (p_ >= t_.size() || t_[p_] != '"') fail_at(p_, "unexpected " + describe(p_) + ", expected a key (a string)");
        const std::size_t at = p_;
        const auto [key, key_size] = string_body();
        skip_space();
        if (p_ >= t_.size() || t_[p_] != ':') fail_at(p_, "unexpected " + describe(p_) + ", expected ':' after a key");
        ++p_;
        const std::uint32_t child = std::uint32_t(d_.values_.size());
        value(v, std::uint32_t(members_.size() - base), depth + 1);
        members_.push_back({key, key_size, child, at});
        skip_space();
        if (p_ < t_.size() && t_[p_] == ',') {
          ++p_;
          continue;
        }
        if (p_ < t_.size() && t_[p_] == '}') {
          ++p_;
          break;
        }
        fail_at(p_, "unexpected " + describe(p_) + ", expected ',' or '}' after an object member");
      }
    }
    refuse_duplicates(base);
    d_.values_[v].first = std::uint32_t(d_.members_.size());
    d_.values_[v].count = std::uint32_t(members_.size() - base);
    for (std::size_t i = base; i < members_.size(); ++i)
      d_.members_.push_back({members_[i].key, members_[i].key_size, members_[i].value});
    members_.resize(base);
  }

  std::string_view key_text(const PendingMember& m) const { return {d_.chars_.data() + m.key, m.key_size}; }

  // The first member whose key an earlier member of the object (members_[base..]) already has.
  void refuse_duplicates(std::size_t base) {
    const std::size_t n = members_.size() - base;
    std::size_t dup = members_.size();
    if (n <= 8) {
      for (std::size_t i = base + 1; i < members_.size() && dup == members_.size(); ++i)
        for (std::size_t j = base; j < i; ++j)
          if (key_text(members_[i]) == key_text(members_[j])) {
            dup = i;
            break;
          }
    } else {
      std::vector<std::size_t> order(n);
      for (std::size_t i = 0; i < n; ++i) order[i] = base + i;
      std::stable_sort(order.begin(), order.end(),
                       [&](std::size_t a, std::size_t b) { return key_text(members_[a]) < key_text(members_[b]); });
      for (std::size_t i = 1; i < n; ++i)
        if (key_text(members_[order[i]]) == key_text(members_[order[i - 1]])) dup = std::min(dup, order[i]);
    }
    if (dup != members_.size())
      fail_at(members_[dup].at, "duplicate key \"" + std::string(key_text(members_[dup])) + "\" in an object");
  }

  // A string from the opening quote at p_; its bytes are appended to chars_ (escapes decoded).
  std::pair<std::uint32_t, std::uint32_t> string_body() {
    std::string& out = d_.chars_;
    const std::size_t first = out.size();
    ++p_;
    for (;;) {
      const std::size_t run = p_;
      while (p_ < t_.size()) {
        const unsigned char c = static_cast<unsigned char>(t_[p_]);
        if (c == '"' || c == '\\' || c < 0x20 || c >= 0x80) break;
        ++p_;
      }
      out.append(t_.data() + run, p_ - run);
      if (p_ >= t_.size()) fail_at(p_, "unexpected end of input in a string");
      const unsigned char c = static_cast<unsigned char>(t_[p_]);
      if (c == '"') {
        ++p_;
        break;
      }
      if (c == '\\') {
        escape(out);
      } else if (c < 0x20) {
        char buf[64];
        std::snprintf(buf, sizeof buf, "control character U+%04X in a string (write it as an escape)", c);
        fail_at(p_, buf);
      } else {
        const std::size_t k =
            utf8_sequence(reinterpret_cast<const unsigned char*>(t_.data()) + p_, t_.size() - p_);
        if (k == 0) fail_at(p_, "invalid UTF-8 in a string (" + describe(p_) + ")");
        out.append(t_.data() + p_, k);
        p_ += k;
      }
    }
    if (out.size() >= Document::kNone) fail_at(p_, "the strings are larger than 4 GiB");
    return {std::uint32_t(first), std::uint32_t(out.size() - first)};
  }

  std::uint32_t hex4(std::size_t at) const {
    std::uint32_t cp = 0;
    for (std::size_t i = 0; i < 4; ++i) {
      const int h = at + i < t_.size() ? hex_value(t_[at + i]) : -1;
      if (h < 0) fail_at(at + i, "expected four hexadecimal digits after \\u");
      cp = cp * 16 + std::uint32_t(h);
    }
    return cp;
  }

  void escape(std::string& out) {
    const std::size_t at = p_;
    if (p_ + 1 >= t_.size()) fail_at(p_ + 1, "unexpected end of input in an escape");
    const char e = t_[p_ + 1];
    p_ += 2;
    switch (e) {
      case '"': out += '"'; return;
      case '\\': out += '\\'; return;
      case '/': out += '/'; return;
      case 'b': out += '\b'; return;
      case 'f': out += '\f'; return;
      case 'n': out += '\n'; return;
      case 'r': out += '\r'; return;
      case 't': out += '\t'; return;
      case 'u': break;
      default: fail_at(at, "invalid escape \\" + std::string(1, e) + " in a string");
    }
    std::uint32_t cp = hex4(p_);
    p_ += 4;
    if (cp >= 0xDC00 && cp <= 0xDFFF) fail_at(at, "a lone low surrogate \\u escape in a string");
    if (cp >= 0xD800 && cp <= 0xDBFF) {
      if (t_.compare(p_, 2, "\\u") != 0) fail_at(p_, "a high surrogate \\u escape must be followed by a low one");
      const std::uint32_t lo = hex4(p_ + 2);
      if (lo < 0xDC00 || lo > 0xDFFF) fail_at(p_, "a high surrogate \\u escape must be followed by a low one");
      p_ += 6;
      cp = 0x10000 + ((cp - 0xD800) << 10) + (lo - 0xDC00);
    }
    append_utf8(out, cp);
  }

  void number(std::uint32_t parent, std::uint32_t slot) {
    const std::size_t start = p_;
    auto digits = [&] {
      const std::size_t s = p_;
      while (p_ < t_.size() && is_digit(t_[p_])) ++p_;
      return p_ - s;
    };
    if (t_[p_] == '-') ++p_;
    if (p_ < t_.size() && t_[p_] == '0') {
      ++p_;
    } else if (digits() == 0) {
      std::string what = "invalid number: expected a digit, got " + describe(p_);
      if (p_ < t_.size() && (t_[p_] == 'I' || t_[p_] == 'i')) what += " (NaN and Infinity are not JSON numbers)";
      fail_at(p_, what);
    }
    bool integral = true;
    if (p_ < t_.size() && t_[p_] == '.') {
      ++p_;
      if (digits() == 0) fail_at(p_, "invalid number: expected a digit after '.', got " + describe(p_));
      integral = false;
    }
    if (p_ < t_.size() && (t_[p_] == 'e' || t_[p_] == 'E')) {
      ++p_;
      if (p_ < t_.size() && (t_[p_] == '+' || t_[p_] == '-')) ++p_;
      if (digits() == 0) fail_at(p_, "invalid number: expected a digit in the exponent, got " + describe(p_));
      integral = false;
    }
    const char* b = t_.data() + start;
    const char* e = t_.data() + p_;
    const std::uint32_t v = add(Kind::number, parent, slot);
    Document::Value& x = d_.values_[v];
    if (integral) {
      long long i = 0;
      const auto r = std::from_chars(b, e, i);
      if (r.ec == std::errc() && r.ptr == e) {
        x.integral = true;
        x.integer = i;
      }
    }
    double f = 0;
    const auto r = std::from_chars(b, e, f);
    if (r.ec == std::errc::result_out_of_range) {
      if (overflows(b, e)) {
        const auto [line, col] = position(start);
        raise<FormatError>(file_, ": number ", std::string(b, e), " at line ", line, ", column ", col,
                           " is not finite as a double (numbers must be finite)");
      }
      f = *b == '-' ? -0.0 : 0.0;  // below the smallest subnormal
    } else if (r.ec != std::errc() || r.ptr != e) {
      fail_at(start, "invalid number " + std::string(b, e));
    }
    x.number = f;
  }

  // Whether a number the double range cannot hold is too big (rather than too small): the
  // decimal exponent of its first non-zero digit is >= 0.
  static bool overflows(const char* b, const char* e) {
    const char* p = b + (*b == '-');
    const char* q = p;
    while (q < e && is_digit(*q)) ++q;
    bool seen = false;
    long long lead = 0;  // decimal exponent of the first non-zero digit, before the exponent part
    for (const char* r = p; r < q; ++r)
      if (*r != '0') {
        seen = true;
        lead = (q - r) - 1;
        break;
      }
    if (q < e && *q == '.') {
      const char* f = ++q;
      while (q < e && is_digit(*q)) ++q;
      for (const char* r = f; !seen && r < q; ++r)
        if (*r != '0') {
          seen = true;
          lead = -((r - f) + 1);
        }
    }
    long long ex = 0;
    if (q < e) {  // 'e' or 'E'
      ++q;
      bool neg = false;
      if (*q == '+' || *q == '-') neg = *q++ == '-';
      for (; q < e; ++q) ex = std::min<long long>(ex * 10 + (*q - '0'), 1000000000LL);
      if (neg) ex = -ex;
    }
    return seen && lead + ex >= 0;
  }

  std::string_view t_;
  const std::string& file_;
  Document& d_;
  std::size_t p_ = 0;
  std::vector<std::uint32_t> items_;
  std::vector<PendingMember> members_;
};

Document::Document(std::string_view text, const std::string& file) { Parser(text, file, *this).run(); }

std::uint32_t Document::find(std::uint32_t v, std::string_view key) const {
  const Value& o = values_[v];
  for (std::uint32_t i = 0; i < o.count; ++i) {
    const Member& m = members_[o.first + i];
    if (std::string_view(chars_.data() + m.key, m.key_size) == key) return m.value;
  }
  return kNone;
}

std::string Document::path(std::uint32_t v) const {
  std::vector<std::uint32_t> chain;
  for (std::uint32_t u = v; values_[u].parent != kNone; u = values_[u].parent) chain.push_back(u);
  std::string out;
  for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
    const Value& c = values_[*it];
    const Value& p = values_[c.parent];
    if (p.kind == Kind::array) {
      out += "[" + std::to_string(c.slot) + "]";
    } else {
      if (!out.empty()) out += ".";
      out += key(c.parent, c.slot);
    }
  }
  return out;
}

}  // namespace hrmplan::detail::json_io
