#pragma once
// The strict JSON reader every file format uses (scenes, agent sets, operator configs, studies):
// a key given twice is an error at its JSON path, a syntax error names the line and column, an
// unknown key is refused with the keys allowed there, and every typed accessor names the JSON
// path, the value and the valid range. One error type: a line "<file>: <where>: <problem>".

#include <cstdint>
#include <filesystem>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

namespace mkp::json_reader {

using json = nlohmann::json;

/// A bad file at a process boundary; what() is one line "<file>: <where>: <problem>". The readers'
/// own error types (scene::SceneError, study::StudyError, ...) derive from it.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Newlines (e.g. from a nested library's message) become spaces: the error stays one line.
std::string oneLine(std::string text);

/// "a.b", "a[3]", and "(top level)" for the root.
std::string child(const std::string& path, const std::string& key);
std::string element(const std::string& path, std::size_t i);
std::string where(const std::string& path);

class Reader {
 public:
  /// Throws the message (one line) as the caller's error type; must not return.
  using Raise = void (*)(const std::string& message);

  /// `origin` names the file in every message; `raise` throws the format's own error type.
  explicit Reader(std::string origin, Raise raise = nullptr);

  const std::string& origin() const { return origin_; }

  [[noreturn]] void fail(const std::string& where, const std::string& problem) const;

  /// Reads `file` (`what`: "scene" gives "scene file not found", "scene file is empty", ...).
  json parseFile(const std::filesystem::path& file, const char* what) const;
  /// Parses `text` strictly: duplicate keys, syntax errors at line and column, numbers too large.
  json parse(const std::string& text) const;

  // ---- Typed accessors: each failure names the path, the value and what is valid ----
  void requireObject(const json& v, const std::string& path) const;
  /// Refuses any key not in `allowed`, naming the keys allowed there.
  void allowKeys(const json& obj, const std::string& path,
                 std::initializer_list<const char*> allowed) const;
  /// requireObject + allowKeys.
  void object(const json& v, const std::string& path,
              std::initializer_list<const char*> allowed) const;
  const json& required(const json& obj, const char* key, const std::string& path) const;
  static const json* optional(const json& obj, const char* key);

  double number(const json& v, const std::string& path) const;  // finite
  double positive(const json& v, const std::string& path) const;
  /// [lo, hi] (or (lo, hi] when lo_open); `unit` follows the range ("m", "deg", or "").
  double inRange(const json& v, const std::string& path, double lo, double hi,
                 const char* unit = "", bool lo_open = false) const;
  /// An integral number within [lo, hi].
  std::int64_t integer(const json& v, const std::string& path, std::int64_t lo,
                       std::int64_t hi) const;
  bool boolean(const json& v, const std::string& path) const;
  std::string string(const json& v, const std::string& path) const;
  const json& array(const json& v, const std::string& path) const;
  /// An array of exactly n numbers.
  const json& numbers(const json& v, const std::string& path, std::size_t n) const;
  double numberOr(const json& obj, const char* key, const std::string& path, double fallback) const;

 private:
  std::string origin_;
  Raise raise_;
};

}  // namespace mkp::json_reader
