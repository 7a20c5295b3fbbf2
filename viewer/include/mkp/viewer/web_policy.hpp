#pragma once
// What the viewer serves and to whom: a fixed table of the page's files (nothing else is ever
// read from disk, so no path can traverse out of it), the Origin check for WebSocket upgrades
// (a page from another site must not drive a session) and the Host check against DNS rebinding
// when bound to loopback.

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace mkp::viewer {

struct StaticFile {
  std::filesystem::path path;
  std::string content_type;
};

/// URL path -> file. Copyable value type.
class StaticFiles {
 public:
  /// The page's files: web_dir/{index.html, main.js, style.css} and three.js from node_modules
  /// (three/build/three.module.js, three/examples/jsm/controls/OrbitControls.js).
  static StaticFiles page(const std::filesystem::path& web_dir,
                          const std::filesystem::path& node_modules);

  void add(std::string url_path, std::filesystem::path file, std::string content_type);
  /// The file for a request target: the query string is ignored, "/" means "/index.html";
  /// anything not in the table (including every "..", "%2e%2e", "//" variant) is nullopt.
  [[nodiscard]] std::optional<StaticFile> lookup(std::string_view target) const;
  /// Files in the table that do not exist on disk (reported at start-up).
  [[nodiscard]] std::vector<std::filesystem::path> missing() const;
  [[nodiscard]] const std::map<std::string, StaticFile, std::less<>>& table() const {
    return table_;
  }

 private:
  std::map<std::string, StaticFile, std::less<>> table_;
};

/// Origins and hosts the server accepts.
class OriginPolicy {
 public:
  /// bind: the address the server listens on; port: its port; extra: further allowed origins
  /// ("http://host:port", compared exactly, case-insensitively).
  OriginPolicy(std::string bind, unsigned port, std::vector<std::string> extra = {});
  /// A WebSocket upgrade is accepted without Origin (non-browser tools; browsers always send
  /// one) or with an Origin naming this server: http://{127.0.0.1,localhost,[::1],bind}:port.
  [[nodiscard]] bool originAllowed(std::optional<std::string_view> origin) const;
  /// When bound to a loopback address, the Host header must name a loopback host and our port
  /// (DNS rebinding); any Host is accepted otherwise.
  [[nodiscard]] bool hostAllowed(std::string_view host) const;
  void setPort(unsigned port);

 private:
  std::string bind_;
  unsigned port_;
  std::vector<std::string> extra_;
  [[nodiscard]] std::vector<std::string> hosts() const;
};

}  // namespace mkp::viewer
