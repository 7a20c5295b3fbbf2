#include "mkp/mesh_cache/mesh_cache.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <bit>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <span>
#include <type_traits>

#include "mkp/collision/environment_model.hpp"
#include "mkp/mesh/mesh_file.hpp"
#include "mkp/model_cache/model_cache.hpp"

namespace mkp::mesh_cache {
namespace fs = std::filesystem;

namespace {

struct Header {
  std::uint64_t magic;
  std::uint32_t version;
  std::uint32_t header_bytes;
  std::uint64_t total_bytes;
  std::uint64_t key;
  std::uint64_t payload_hash;  // chained over every piece after the header, in order
  std::uint64_t part_count;
  std::uint64_t reserved[2];
};
// Then per part: PartRecord, its name, path and summary bytes, vertices (3 doubles each),
// triangles (3 uint32 each), bounds_solid (one byte a triangle).
struct PartRecord {
  std::uint32_t name_bytes, path_bytes, summary_bytes;
  std::uint8_t shell_kind;  // mesh::ShellKind, kMixed when the components differ
  std::uint8_t pad[3];
  std::uint64_t vertex_count, triangle_count;
};
static_assert(std::is_trivially_copyable_v<Header> && sizeof(Header) == 64);
static_assert(std::is_trivially_copyable_v<PartRecord> && sizeof(PartRecord) == 32);
static_assert(sizeof(Eigen::Vector3d) == 24 && sizeof(std::array<std::uint32_t, 3>) == 12);
constexpr std::uint8_t kMixed = 255;
constexpr std::size_t kMaxString = 4096;

using Clock = std::chrono::steady_clock;

template <class T>
std::span<const std::byte> bytesOf(const T* p, std::size_t n) {
  return {reinterpret_cast<const std::byte*>(p), n * sizeof(T)};
}

// The hash of the file's bytes, read in fixed chunks (so the chain is the same on every load);
// nullopt when it cannot be read (the importer then says why, as without a cache).
std::optional<std::uint64_t> fileKey(const fs::path& file, double scale) {
  const int fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return std::nullopt;
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    return std::nullopt;
  }
  constexpr std::size_t kChunk = 8u << 20;
  std::vector<std::byte> buf(kChunk);
  std::uint64_t h = 0x6d657368ULL, size = 0;
  for (;;) {
    const ssize_t n = ::read(fd, buf.data(), buf.size());
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      ::close(fd);
      return std::nullopt;
    }
    if (n == 0) break;
    h = collision::hashBytes(buf.data(), static_cast<std::size_t>(n), h);
    size += static_cast<std::uint64_t>(n);
  }
  ::close(fd);
  const std::string ext = file.extension().string();
  const std::uint64_t words[] = {size, std::bit_cast<std::uint64_t>(scale), kVersion,
                                 std::bit_cast<std::uint64_t>(mesh::kRelativeWeldTolerance)};
  h = collision::hashBytes(words, sizeof(words), h);
  return collision::hashBytes(ext.data(), ext.size(), h);
}

std::string entryName(std::uint64_t key) {
  return fmt::format("{:016x}{}", key, model_cache::kMeshPartsSuffix);
}

// Reads an entry into parts; an empty string when it is whole and its own, else why not.
class EntryReader {
 public:
  explicit EntryReader(int fd, std::uint64_t size) : fd_(fd), size_(size) {}
  // Reads n bytes into p, chaining them into the payload hash.
  bool read(void* p, std::uint64_t n) {
    if (n > size_ - at_) return false;
    auto* out = static_cast<char*>(p);
    std::uint64_t done = 0;
    while (done < n) {
      const ssize_t r = ::pread(fd_, out + done, n - done, static_cast<off_t>(at_ + done));
      if (r < 0 && errno == EINTR) continue;
      if (r <= 0) return false;
      done += static_cast<std::uint64_t>(r);
    }
    at_ += n;
    hash_ = collision::hashBytes(p, n, hash_);
    return true;
  }
  void startPayload() { hash_ = 0; }
  [[nodiscard]] std::uint64_t left() const { return size_ - at_; }
  [[nodiscard]] std::uint64_t hash() const { return hash_; }

 private:
  int fd_;
  std::uint64_t size_, at_ = 0, hash_ = 0;
};

std::string readEntry(const fs::path& entry, std::uint64_t key, std::vector<LoadedPart>& parts) {
  const int fd = ::open(entry.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0)
    return errno == ENOENT ? std::string() : fmt::format("cannot open: {}", std::strerror(errno));
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    ::close(fd);
    return "cannot stat";
  }
  EntryReader in(fd, static_cast<std::uint64_t>(st.st_size));
  auto fail = [&](std::string why) {
    ::close(fd);
    parts.clear();
    return why;
  };
  Header h{};
  if (!in.read(&h, sizeof(h))) return fail("shorter than its header");
  if (h.magic != kMagic) return fail("not a mesh cache entry (bad magic)");
  if (h.version != kVersion) {
    return fail(fmt::format("version {}, this build reads {}", h.version, kVersion));
  }
  if (h.header_bytes != sizeof(Header)) return fail("header of another size");
  if (h.total_bytes != static_cast<std::uint64_t>(st.st_size)) {
    return fail(fmt::format("says {} bytes, {} are there (truncated?)", h.total_bytes, st.st_size));
  }
  if (h.key != key) return fail("it holds another file");
  if (h.part_count == 0 || h.part_count > in.left() / sizeof(PartRecord)) {
    return fail("part count out of range");
  }
  in.startPayload();
  parts.resize(h.part_count);
  for (LoadedPart& p : parts) {
    PartRecord r{};
    if (!in.read(&r, sizeof(r))) return fail("truncated part record");
    if (r.name_bytes > kMaxString || r.path_bytes > kMaxString || r.summary_bytes > kMaxString ||
        r.vertex_count >= (1ULL << 32) || r.vertex_count * 24 + r.triangle_count * 13 > in.left()) {
      return fail("part sizes out of range");
    }
    if (r.shell_kind != kMixed &&
        r.shell_kind > static_cast<std::uint8_t>(mesh::ShellKind::kHollow))
      return fail("bad shell kind");
    p.part.name.resize(r.name_bytes);
    p.part.path.resize(r.path_bytes);
    p.shells.resize(r.summary_bytes);
    if (!in.read(p.part.name.data(), r.name_bytes) || !in.read(p.part.path.data(), r.path_bytes) ||
        !in.read(p.shells.data(), r.summary_bytes)) {
      return fail("truncated names");
    }
    if (r.shell_kind != kMixed) p.shell_kind = static_cast<mesh::ShellKind>(r.shell_kind);
    p.part.mesh.vertices.resize(r.vertex_count);
    p.part.mesh.triangles.resize(r.triangle_count);
    p.bounds_solid.resize(r.triangle_count);
    if (!in.read(p.part.mesh.vertices.data(), r.vertex_count * 24) ||
        !in.read(p.part.mesh.triangles.data(), r.triangle_count * 12) ||
        !in.read(p.bounds_solid.data(), r.triangle_count)) {
      return fail("truncated mesh");
    }
    for (const auto& v : p.part.mesh.vertices)
      if (!v.allFinite()) return fail("a vertex is not finite");
    for (const auto& t : p.part.mesh.triangles)
      for (const std::uint32_t v : t)
        if (v >= r.vertex_count) return fail("a triangle is out of range");
    for (const std::uint8_t b : p.bounds_solid)
      if (b > 1) return fail("a bad solid flag");
  }
  if (in.left() != 0) return fail("bytes after the last part");
  if (in.hash() != h.payload_hash) return fail("payload hash does not match (damaged file)");
  ::close(fd);
  return {};
}

// The pieces of an entry, in file order; `records` and `header` must outlive them.
std::vector<std::span<const std::byte>> piecesOf(const std::vector<LoadedPart>& parts,
                                                 std::uint64_t key, Header& header,
                                                 std::vector<PartRecord>& records) {
  std::vector<std::span<const std::byte>> pieces;
  records.resize(parts.size());
  pieces.push_back(bytesOf(&header, 1));
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const LoadedPart& p = parts[i];
    PartRecord& r = records[i];
    r.name_bytes = static_cast<std::uint32_t>(p.part.name.size());
    r.path_bytes = static_cast<std::uint32_t>(p.part.path.size());
    r.summary_bytes = static_cast<std::uint32_t>(p.shells.size());
    r.shell_kind = p.shell_kind ? static_cast<std::uint8_t>(*p.shell_kind) : kMixed;
    r.vertex_count = p.part.mesh.vertices.size();
    r.triangle_count = p.part.mesh.triangles.size();
    pieces.push_back(bytesOf(&r, 1));
    pieces.push_back(bytesOf(p.part.name.data(), p.part.name.size()));
    pieces.push_back(bytesOf(p.part.path.data(), p.part.path.size()));
    pieces.push_back(bytesOf(p.shells.data(), p.shells.size()));
    pieces.push_back(bytesOf(p.part.mesh.vertices.data(), p.part.mesh.vertices.size()));
    pieces.push_back(bytesOf(p.part.mesh.triangles.data(), p.part.mesh.triangles.size()));
    pieces.push_back(bytesOf(p.bounds_solid.data(), p.bounds_solid.size()));
  }
  header = Header{};
  header.magic = kMagic;
  header.version = kVersion;
  header.header_bytes = sizeof(Header);
  header.key = key;
  header.part_count = parts.size();
  std::uint64_t hash = 0, total = 0;
  for (std::size_t i = 1; i < pieces.size(); ++i) {
    hash = collision::hashBytes(pieces[i].data(), pieces[i].size(), hash);
    total += pieces[i].size();
  }
  header.payload_hash = hash;
  header.total_bytes = sizeof(Header) + total;
  return pieces;
}

bool tooLongForAnEntry(const std::vector<LoadedPart>& parts) {
  for (const auto& p : parts)
    if (p.part.name.size() > kMaxString || p.part.path.size() > kMaxString ||
        p.shells.size() > kMaxString)
      return true;
  return false;
}

}  // namespace

fs::path entryFor(const fs::path& file, double scale, const fs::path& cache_dir) {
  const auto key = fileKey(file, scale);
  if (!key) throw mesh::MeshError(file.string() + ": cannot be read");
  return cache_dir / entryName(*key);
}

fs::path defaultDir() { return model_cache::defaultDir(); }

std::vector<LoadedPart> loadParts(const fs::path& file, double scale, const fs::path& cache_dir,
                                  LoadInfo* info, std::size_t min_triangles) {
  const auto start = Clock::now();
  LoadInfo local;
  LoadInfo& out = info ? *info : local;
  out = LoadInfo{};
  std::vector<LoadedPart> parts;
  std::uint64_t key = 0;
  fs::path entry;
  const std::optional<std::uint64_t> file_key =
      cache_dir.empty() ? std::nullopt : fileKey(file, scale);
  if (file_key) {
    key = *file_key;
    entry = cache_dir / entryName(key);
    const std::string why = readEntry(entry, key, parts);
    if (why.empty() && !parts.empty()) {
      out.cache_hit = true;
      model_cache::markUsed(entry);
      out.seconds = std::chrono::duration<double>(Clock::now() - start).count();
      return parts;
    }
    if (!why.empty()) {
      out.note = fmt::format("cached mesh {} refused ({}); loading the file", entry.string(), why);
      std::error_code ec;
      fs::remove(entry, ec);
    }
  }
  for (mesh::MeshPart& p : mesh::loadMeshParts(file, scale)) {
    LoadedPart l;
    mesh::ShellClassification c = mesh::classifyShells(p.mesh);
    l.shell_kind = c.overall();
    l.shells = c.summary();
    l.bounds_solid = std::move(c.bounds_solid);
    l.part = std::move(p);
    parts.push_back(std::move(l));
  }
  std::size_t triangles = 0;
  for (const auto& p : parts) triangles += p.part.mesh.triangles.size();
  if (file_key && triangles >= min_triangles && !tooLongForAnEntry(parts)) {
    Header header;
    std::vector<PartRecord> records;
    const auto pieces = piecesOf(parts, key, header, records);
    std::string why;
    if (!model_cache::storeEntry(cache_dir, entry.filename().string(), pieces, why) &&
        !why.empty()) {
      out.note = (out.note.empty() ? "" : out.note + "; ") + "mesh not cached: " + why;
    }
  }
  out.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return parts;
}

}  // namespace mkp::mesh_cache
