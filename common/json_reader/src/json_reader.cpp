#include "mkp/json_reader/json_reader.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <vector>

namespace mkp::json_reader {

namespace {

/// Thrown by the parser callback for a key repeated within one object.
struct DuplicateKey {
  std::string path;
};

std::string join(std::initializer_list<const char*> items) {
  std::string out;
  for (const char* item : items) {
    if (!out.empty()) out += ", ";
    out += item;
  }
  return out;
}

[[noreturn]] void raiseError(const std::string& message) { throw Error(message); }

}  // namespace

std::string oneLine(std::string text) {
  std::replace_if(
      text.begin(), text.end(), [](char c) { return c == '\n' || c == '\r'; }, ' ');
  return text;
}

std::string child(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}
std::string element(const std::string& path, std::size_t i) {
  return fmt::format("{}[{}]", path, i);
}
std::string where(const std::string& path) { return path.empty() ? "(top level)" : path; }

Reader::Reader(std::string origin, Raise raise)
    : origin_(std::move(origin)), raise_(raise ? raise : raiseError) {}

void Reader::fail(const std::string& where, const std::string& problem) const {
  raise_(oneLine(fmt::format("{}: {}: {}", origin_, where, problem)));
  throw Error("unreachable: a Reader's raise function returned");  // keeps [[noreturn]] true
}

json Reader::parseFile(const std::filesystem::path& file, const char* what) const {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(file, ec)) fail("file", fmt::format("{} file not found", what));
  if (!fs::is_regular_file(file, ec)) fail("file", "not a regular file");
  std::ifstream in(file, std::ios::binary);
  std::stringstream buffer;
  buffer << in.rdbuf();
  if (!in.good() && !in.eof()) fail("file", fmt::format("cannot read {} file", what));
  const std::string text = buffer.str();
  if (text.find_first_not_of(" \t\r\n") == std::string::npos)
    fail("file", fmt::format("{} file is empty", what));
  return parse(text);
}

json Reader::parse(const std::string& text) const {
  // Track the JSON path while parsing so a repeated key (which nlohmann would silently
  // overwrite) is reported where it occurs.
  struct Frame {
    bool array = false;
    std::size_t next_index = 0;
    std::string key;
    std::set<std::string> keys;
  };
  std::vector<Frame> frames;
  auto pathOf = [&frames](std::size_t depth) {
    std::string path;
    for (std::size_t i = 0; i < depth; ++i) {
      path = frames[i].array ? element(path, frames[i].next_index - 1) : child(path, frames[i].key);
    }
    return path;
  };
  auto enterValue = [&frames]() {
    if (!frames.empty() && frames.back().array) ++frames.back().next_index;
  };
  const json::parser_callback_t callback = [&](int /*depth*/, json::parse_event_t event,
                                               json& parsed) {
    switch (event) {
      case json::parse_event_t::object_start:
      case json::parse_event_t::array_start:
        enterValue();
        frames.push_back({event == json::parse_event_t::array_start, 0, {}, {}});
        break;
      case json::parse_event_t::object_end:
      case json::parse_event_t::array_end:
        if (!frames.empty()) frames.pop_back();
        break;
      case json::parse_event_t::key: {
        Frame& top = frames.back();
        const auto& name = parsed.get_ref<const std::string&>();
        top.key = name;
        if (!top.keys.insert(name).second) throw DuplicateKey{pathOf(frames.size())};
        break;
      }
      case json::parse_event_t::value:
        enterValue();
        break;
    }
    return true;
  };

  try {
    return json::parse(text, callback);
  } catch (const DuplicateKey& d) {
    fail(d.path, "duplicate key");
  } catch (const json::parse_error& e) {
    // Position from the byte offset (1-based: the character where parsing stopped).
    const std::size_t stop = std::min<std::size_t>(e.byte == 0 ? 0 : e.byte - 1, text.size());
    std::size_t line = 1, column = 1;
    for (std::size_t i = 0; i < stop; ++i) {
      if (text[i] == '\n') {
        ++line;
        column = 1;
      } else {
        ++column;
      }
    }
    // nlohmann's what(): "[json.exception.parse_error.101] parse error at line L, column C: X"
    std::string why = e.what();
    const auto colon = why.find(": ");
    if (colon != std::string::npos) why = why.substr(colon + 2);
    fail(fmt::format("line {}, column {}", line, column), "JSON syntax error: " + why);
  } catch (const json::out_of_range& e) {
    // A number too large for a double (e.g. 1e999): the value being parsed when the lexer gave
    // up is the next element of the innermost container.
    std::string path = pathOf(frames.empty() ? 0 : frames.size() - 1);
    if (!frames.empty()) {
      const Frame& top = frames.back();
      path = top.array ? element(path, top.next_index) : child(path, top.key);
    }
    std::string why = e.what();
    const auto bracket = why.find("] ");
    if (bracket != std::string::npos) why = why.substr(bracket + 2);
    fail(where(path), fmt::format("number is not finite ({})", why));
  }
}

void Reader::requireObject(const json& v, const std::string& path) const {
  if (!v.is_object()) fail(where(path), fmt::format("expected an object, got {}", v.type_name()));
}

void Reader::allowKeys(const json& obj, const std::string& path,
                       std::initializer_list<const char*> allowed) const {
  for (const auto& item : obj.items()) {
    if (std::none_of(allowed.begin(), allowed.end(),
                     [&](const char* a) { return item.key() == a; })) {
      fail(child(path, item.key()), fmt::format("unknown key (allowed here: {})", join(allowed)));
    }
  }
}

void Reader::object(const json& v, const std::string& path,
                    std::initializer_list<const char*> allowed) const {
  requireObject(v, path);
  allowKeys(v, path, allowed);
}

const json& Reader::required(const json& obj, const char* key, const std::string& path) const {
  const auto it = obj.find(key);
  if (it == obj.end()) fail(child(path, key), "missing required field");
  return *it;
}

const json* Reader::optional(const json& obj, const char* key) {
  const auto it = obj.find(key);
  return it == obj.end() ? nullptr : &*it;
}

double Reader::number(const json& v, const std::string& path) const {
  if (!v.is_number()) fail(where(path), fmt::format("expected a number, got {}", v.type_name()));
  const double x = v.get<double>();
  if (!std::isfinite(x)) fail(where(path), "number is not finite");
  return x;
}

double Reader::positive(const json& v, const std::string& path) const {
  const double x = number(v, path);
  if (!(x > 0.0)) fail(where(path), fmt::format("must be > 0, got {}", x));
  return x;
}

double Reader::inRange(const json& v, const std::string& path, double lo, double hi,
                       const char* unit, bool lo_open) const {
  const double x = number(v, path);
  if (x < lo || x > hi || (lo_open && x == lo)) {
    fail(where(path), fmt::format("must be in {}{}, {}]{}{}, got {}", lo_open ? "(" : "[", lo, hi,
                                  *unit ? " " : "", unit, x));
  }
  return x;
}

std::int64_t Reader::integer(const json& v, const std::string& path, std::int64_t lo,
                             std::int64_t hi) const {
  if (!v.is_number()) fail(where(path), fmt::format("expected an integer, got {}", v.type_name()));
  const double x = v.get<double>();
  if (!std::isfinite(x) || x != std::floor(x) || x < static_cast<double>(lo) ||
      x > static_cast<double>(hi)) {
    fail(where(path), fmt::format("expected an integer from {} to {}, got {}", lo, hi, v.dump()));
  }
  return v.is_number_integer() ? v.get<std::int64_t>() : static_cast<std::int64_t>(x);
}

bool Reader::boolean(const json& v, const std::string& path) const {
  if (!v.is_boolean())
    fail(where(path), fmt::format("expected true or false, got {}", v.type_name()));
  return v.get<bool>();
}

std::string Reader::string(const json& v, const std::string& path) const {
  if (!v.is_string()) fail(where(path), fmt::format("expected a string, got {}", v.type_name()));
  return v.get<std::string>();
}

const json& Reader::array(const json& v, const std::string& path) const {
  if (!v.is_array()) fail(where(path), fmt::format("expected an array, got {}", v.type_name()));
  return v;
}

const json& Reader::numbers(const json& v, const std::string& path, std::size_t n) const {
  array(v, path);
  if (v.size() != n) {
    fail(where(path), fmt::format("expected an array of {} numbers, got {} elements", n, v.size()));
  }
  for (std::size_t i = 0; i < n; ++i) number(v[i], element(path, i));
  return v;
}

double Reader::numberOr(const json& obj, const char* key, const std::string& path,
                        double fallback) const {
  const json* v = optional(obj, key);
  return v ? number(*v, child(path, key)) : fallback;
}

}  // namespace mkp::json_reader
