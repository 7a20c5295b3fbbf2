#include "step_cache.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <Standard_Version.hxx>
#include <bit>
#include <cstring>
#include <fstream>
#include <random>
#include <string_view>
#include <system_error>

namespace mkp::cad::detail {

namespace fs = std::filesystem;
static_assert(std::endian::native == std::endian::little, "the cache format is little-endian");

namespace {

constexpr char kMagic[8] = {'M', 'K', 'P', 'S', 'T', 'E', 'P', 'C'};
constexpr char kEnd[8] = {'M', 'K', 'P', 'S', 'T', 'E', 'N', 'D'};
constexpr std::uint32_t kVersion = 1;
constexpr std::uint64_t kFnvOffset = 1469598103934665603ULL;
constexpr std::uint64_t kFnvPrime = 1099511628211ULL;
constexpr std::size_t kVersionField = 16;
constexpr const char* kSuffix = ".mkpmesh";

std::uint64_t fnv(std::uint64_t h, const void* data, std::size_t n) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < n; ++i) {
    h ^= p[i];
    h *= kFnvPrime;
  }
  return h;
}

std::string occtVersion() {
  std::string v = OCC_VERSION_COMPLETE;
  v.resize(kVersionField, '\0');
  return v;
}

class Writer {
 public:
  template <class T>
  void put(const T& v) {
    out_.append(reinterpret_cast<const char*>(&v), sizeof(T));
  }
  void bytes(const void* p, std::size_t n) { out_.append(static_cast<const char*>(p), n); }
  void str(const std::string& s) {
    put(static_cast<std::uint32_t>(s.size()));
    out_ += s;
  }
  std::string& data() { return out_; }

 private:
  std::string out_;
};

class Reader {
 public:
  explicit Reader(std::string_view in) : in_(in) {}
  bool bytes(void* p, std::size_t n) {
    if (n > in_.size() - pos_) return false;
    std::memcpy(p, in_.data() + pos_, n);
    pos_ += n;
    return true;
  }
  template <class T>
  bool get(T& v) {
    return bytes(&v, sizeof(T));
  }
  bool str(std::string& s) {
    std::uint32_t n = 0;
    if (!get(n) || n > in_.size() - pos_) return false;
    s.assign(in_.data() + pos_, n);
    pos_ += n;
    return true;
  }
  [[nodiscard]] std::size_t left() const { return in_.size() - pos_; }

 private:
  std::string_view in_;
  std::size_t pos_ = 0;
};

}  // namespace

std::optional<CacheKey> keyOf(const fs::path& file, double linear, double angular,
                              std::string& why) {
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    why = "cannot open the STEP file";
    return std::nullopt;
  }
  CacheKey k;
  k.linear = linear;
  k.angular = angular;
  k.content_hash = kFnvOffset;
  std::vector<char> buf(1 << 20);
  while (in) {
    in.read(buf.data(), static_cast<std::streamsize>(buf.size()));
    const auto n = static_cast<std::size_t>(in.gcount());
    k.content_hash = fnv(k.content_hash, buf.data(), n);
    k.file_size += n;
  }
  if (in.bad()) {
    why = "cannot read the STEP file";
    return std::nullopt;
  }
  return k;
}

std::string entryName(const fs::path& file, const CacheKey& key) {
  std::uint64_t p = fnv(kFnvOffset, &key.linear, sizeof(double));
  p = fnv(p, &key.angular, sizeof(double));
  p = fnv(p, &kVersion, sizeof(kVersion));
  return fmt::format("{}.{:016x}-{:08x}{}", file.filename().string(), key.content_hash,
                     static_cast<std::uint32_t>(p ^ (p >> 32)), kSuffix);
}

std::optional<CachedModel> decode(std::string_view data, const CacheKey& key, std::string& why,
                                  const std::string& what) {
  Reader r(data);
  char magic[8];
  std::uint32_t version = 0, reserved = 0, parts = 0;
  CacheKey k;
  CachedModel m;
  std::string occt(kVersionField, '\0');
  const bool header = r.bytes(magic, 8) && r.get(version) && r.get(reserved) &&
                      r.get(k.content_hash) && r.get(k.file_size) && r.get(k.linear) &&
                      r.get(k.angular) && r.get(m.unit_m) && r.bytes(occt.data(), kVersionField) &&
                      r.get(parts);
  if (!header || std::memcmp(magic, kMagic, 8) != 0 || version != kVersion) {
    why = "damaged or old entry " + what;
    return std::nullopt;
  }
  if (k.content_hash != key.content_hash || k.file_size != key.file_size ||
      k.linear != key.linear || k.angular != key.angular || occt != occtVersion()) {
    why = "entry made for another file content, deflection or OCCT version";
    return std::nullopt;
  }
  for (std::uint32_t i = 0; i < parts; ++i) {
    StepPart p;
    std::uint64_t nv = 0, nt = 0;
    if (!r.str(p.name) || !r.str(p.path) || !r.str(p.kind) || !r.get(nv) || !r.get(nt) ||
        nv > r.left() / 24 || nt > r.left() / 12) {
      why = "damaged entry " + what;
      return std::nullopt;
    }
    p.mesh_F.vertices.resize(nv);
    p.mesh_F.triangles.resize(nt);
    for (auto& v : p.mesh_F.vertices) r.bytes(v.data(), 24);
    for (auto& t : p.mesh_F.triangles) r.bytes(t.data(), 12);
    for (const auto& t : p.mesh_F.triangles) {
      for (auto idx : t) {
        if (idx >= nv) {
          why = "damaged entry " + what;
          return std::nullopt;
        }
      }
    }
    m.parts.push_back(std::move(p));
  }
  char end[8];
  if (!r.bytes(end, 8) || std::memcmp(end, kEnd, 8) != 0 || r.left() != 0) {
    why = "damaged entry " + what;
    return std::nullopt;
  }
  return m;
}

std::optional<CachedModel> readEntry(const fs::path& entry, const CacheKey& key, std::string& why) {
  std::error_code ec;
  if (!fs::is_regular_file(entry, ec)) {
    why = "no entry";
    return std::nullopt;
  }
  std::ifstream in(entry, std::ios::binary);
  std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (!in.good() && !in.eof()) {
    why = "cannot read " + entry.string();
    return std::nullopt;
  }
  return decode(data, key, why, entry.string());
}

std::string encode(const CacheKey& key, const CachedModel& model) {
  Writer w;
  w.bytes(kMagic, 8);
  w.put(kVersion);
  w.put(std::uint32_t{0});
  w.put(key.content_hash);
  w.put(key.file_size);
  w.put(key.linear);
  w.put(key.angular);
  w.put(model.unit_m);
  const std::string occt = occtVersion();
  w.bytes(occt.data(), kVersionField);
  w.put(static_cast<std::uint32_t>(model.parts.size()));
  for (const auto& p : model.parts) {
    w.str(p.name);
    w.str(p.path);
    w.str(p.kind);
    w.put(static_cast<std::uint64_t>(p.mesh_F.vertices.size()));
    w.put(static_cast<std::uint64_t>(p.mesh_F.triangles.size()));
    for (const auto& v : p.mesh_F.vertices) w.bytes(v.data(), 24);
    for (const auto& t : p.mesh_F.triangles) w.bytes(t.data(), 12);
  }
  w.bytes(kEnd, 8);
  return std::move(w.data());
}

bool writeEntry(const fs::path& dir, const std::string& name, const CacheKey& key,
                const CachedModel& model, std::string& why) {
  const std::string bytes = encode(key, model);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) {
    why = fmt::format("cannot create {}: {}", dir.string(), ec.message());
    return false;
  }
  // A unique temporary name, then rename: concurrent loads never see half an entry.
  const fs::path tmp = dir / fmt::format(".{}.{}.{}.tmp", name, ::getpid(), std::random_device{}());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) {
      why = fmt::format("cannot write in {}", dir.string());
      return false;
    }
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    out.close();
    if (!out) {
      fs::remove(tmp, ec);
      why = fmt::format("cannot write {}", tmp.string());
      return false;
    }
  }
  fs::rename(tmp, dir / name, ec);
  if (ec) {
    why = fmt::format("cannot rename into {}: {}", (dir / name).string(), ec.message());
    fs::remove(tmp, ec);
    return false;
  }
  return true;
}

void pruneStale(const fs::path& dir, const fs::path& file, const CacheKey& key) {
  const std::string prefix = file.filename().string() + ".";
  const std::string keep = fmt::format("{}{:016x}-", prefix, key.content_hash);
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string n = it->path().filename().string();
    // Our own names only: "<file name>.<16 hex>-<8 hex>.mkpmesh".
    const bool ours = n.size() == prefix.size() + 16 + 1 + 8 + std::strlen(kSuffix) &&
                      n.starts_with(prefix) && n.ends_with(kSuffix);
    if (ours && !n.starts_with(keep)) {
      std::error_code rm;
      fs::remove(it->path(), rm);
    }
  }
}

}  // namespace mkp::cad::detail
