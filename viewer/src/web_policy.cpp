#include "mkp/viewer/web_policy.hpp"

#include <algorithm>
#include <cctype>

namespace mkp::viewer {

namespace fs = std::filesystem;

namespace {
std::string lower(std::string_view s) {
  std::string out(s);
  std::transform(out.begin(), out.end(), out.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return out;
}
bool isLoopback(std::string_view bind) {
  return bind == "127.0.0.1" || bind == "localhost" || bind == "::1" || bind == "[::1]" ||
         bind.starts_with("127.");
}
}  // namespace

StaticFiles StaticFiles::page(const fs::path& web_dir, const fs::path& node_modules) {
  StaticFiles f;
  f.add("/index.html", web_dir / "index.html", "text/html; charset=utf-8");
  f.add("/main.js", web_dir / "main.js", "text/javascript; charset=utf-8");
  f.add("/style.css", web_dir / "style.css", "text/css; charset=utf-8");
  f.add("/vendor/three/three.module.js", node_modules / "three/build/three.module.js",
        "text/javascript; charset=utf-8");
  f.add("/vendor/three/OrbitControls.js",
        node_modules / "three/examples/jsm/controls/OrbitControls.js",
        "text/javascript; charset=utf-8");
  return f;
}

void StaticFiles::add(std::string url_path, fs::path file, std::string content_type) {
  table_[std::move(url_path)] = StaticFile{std::move(file), std::move(content_type)};
}

std::optional<StaticFile> StaticFiles::lookup(std::string_view target) const {
  const auto q = target.find_first_of("?#");
  std::string_view path = target.substr(0, q);
  if (path == "/" || path.empty()) path = "/index.html";
  // Exact match against the table only: no decoding, no normalisation, nothing built from the
  // request reaches the file system.
  const auto it = table_.find(path);
  if (it == table_.end()) return std::nullopt;
  return it->second;
}

std::vector<fs::path> StaticFiles::missing() const {
  std::vector<fs::path> out;
  for (const auto& [url, f] : table_) {
    std::error_code ec;
    if (!fs::is_regular_file(f.path, ec)) out.push_back(f.path);
  }
  return out;
}

OriginPolicy::OriginPolicy(std::string bind, unsigned port, std::vector<std::string> extra)
    : bind_(std::move(bind)), port_(port), extra_(std::move(extra)) {
  for (auto& e : extra_) e = lower(e);
}

void OriginPolicy::setPort(unsigned port) { port_ = port; }

std::vector<std::string> OriginPolicy::hosts() const {
  // Appended, not ":" + to_string(): GCC 12 at -O3 flags that form with a false -Wrestrict.
  std::string p(1, ':');
  p += std::to_string(port_);
  std::vector<std::string> h = {"127.0.0.1" + p, "localhost" + p, "[::1]" + p};
  if (!bind_.empty() && bind_ != "0.0.0.0" && bind_ != "::") {
    h.push_back(
        (bind_.find(':') != std::string::npos && bind_.front() != '[' ? "[" + bind_ + "]" : bind_) +
        p);
  }
  for (auto& s : h) s = lower(s);
  return h;
}

bool OriginPolicy::originAllowed(std::optional<std::string_view> origin) const {
  if (!origin) return true;
  const std::string o = lower(*origin);
  if (std::find(extra_.begin(), extra_.end(), o) != extra_.end()) return true;
  const std::vector<std::string> allowed = hosts();
  return std::any_of(allowed.begin(), allowed.end(),
                     [&](const auto& h) { return o == "http://" + h; });
}

bool OriginPolicy::hostAllowed(std::string_view host) const {
  if (!isLoopback(bind_)) return true;
  const std::string h = lower(host);
  const std::vector<std::string> allowed = hosts();
  return std::find(allowed.begin(), allowed.end(), h) != allowed.end();
}

}  // namespace mkp::viewer
