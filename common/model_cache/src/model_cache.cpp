#include "mkp/model_cache/model_cache.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <signal.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <random>
#include <vector>

#include "mkp/collision/environment_model.hpp"

namespace mkp::model_cache {
namespace fs = std::filesystem;

namespace {

// ".<entry name>.<pid>.<random>.tmp": whose builder it was, so a later store() knows when it is
// safe to remove.
bool ownerGone(const std::string& name) {
  if (name.size() < 6 || name[0] != '.' || !name.ends_with(".tmp")) return false;
  const std::string stem = name.substr(0, name.size() - 4);
  const auto random_at = stem.rfind('.');
  if (random_at == std::string::npos || random_at == 0) return false;
  const auto pid_at = stem.rfind('.', random_at - 1);
  if (pid_at == std::string::npos || pid_at == 0) return false;
  const long pid =
      std::strtol(stem.substr(pid_at + 1, random_at - pid_at - 1).c_str(), nullptr, 10);
  return pid > 0 && ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH;
}

// An entry of the cache: a collision model or a loaded mesh file (mkp/mesh_cache).
bool isEntry(const std::string& name) {
  return !name.empty() && name[0] != '.' &&
         (name.ends_with(kModelSuffix) || name.ends_with(kMeshPartsSuffix));
}

void removeOrphans(const fs::path& dir) {
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    if (ownerGone(it->path().filename().string())) {
      std::error_code rm;
      fs::remove(it->path(), rm);
    }
  }
}
// The least recently used entries go first (find() refreshes an entry's time) until the folder's
// entries fit in max_bytes; `keep` is never removed.
void pruneToSize(const fs::path& dir, const fs::path& keep, std::uint64_t max_bytes) {
  struct Entry {
    fs::path path;
    fs::file_time_type used;
    std::uint64_t bytes;
  };
  std::vector<Entry> entries;
  std::uint64_t total = 0;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string n = it->path().filename().string();
    if (!isEntry(n)) continue;
    std::error_code e1, e2;
    const auto bytes = fs::file_size(it->path(), e1);
    const auto used = fs::last_write_time(it->path(), e2);
    if (e1 || e2) continue;
    entries.push_back({it->path(), used, bytes});
    total += bytes;
  }
  std::sort(entries.begin(), entries.end(),
            [](const Entry& a, const Entry& b) { return a.used < b.used; });
  for (const Entry& e : entries) {
    if (total <= max_bytes) break;
    if (e.path == keep) continue;
    std::error_code rm;
    if (fs::remove(e.path, rm)) total -= e.bytes;
  }
}
}  // namespace

std::uint64_t defaultMaxBytes() {
  constexpr std::uint64_t kGB = 1000ULL * 1000ULL * 1000ULL;
  if (const char* v = std::getenv("MKP_MODEL_CACHE_MAX_GB"); v != nullptr && v[0] != '\0') {
    char* end = nullptr;
    const double gb = std::strtod(v, &end);
    if (end != v && *end == '\0' && gb >= 0.0 && gb < 1e6) {
      return static_cast<std::uint64_t>(gb * static_cast<double>(kGB));
    }
  }
  return 8 * kGB;
}

fs::path defaultDir() {
  if (const char* d = std::getenv("MKP_MODEL_CACHE"); d != nullptr && d[0] != '\0') {
    if (std::string(d) == "off") return {};
    return fs::path(d);
  }
  if (const char* x = std::getenv("XDG_CACHE_HOME"); x != nullptr && x[0] == '/') {
    return fs::path(x) / "mkp" / "models";
  }
  if (const char* h = std::getenv("HOME"); h != nullptr && h[0] == '/') {
    return fs::path(h) / ".cache" / "mkp" / "models";
  }
  return {};
}

fs::path fileFor(const fs::path& dir, std::uint64_t hash) {
  return dir / fmt::format("{:016x}{}", hash, kModelSuffix);
}

std::optional<Mapped> find(const fs::path& dir, std::uint64_t hash, std::string& note) {
  note.clear();
  if (dir.empty()) return std::nullopt;
  const fs::path file = fileFor(dir, hash);
  const int fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    if (errno != ENOENT)
      note = fmt::format("cannot open {}: {}", file.string(), std::strerror(errno));
    return std::nullopt;
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0 || st.st_size <= 0) {
    ::close(fd);
    note = fmt::format("{} is empty; rebuilding", file.string());
    std::error_code ec;
    fs::remove(file, ec);
    return std::nullopt;
  }
  const auto size = static_cast<std::size_t>(st.st_size);
  void* p = ::mmap(nullptr, size, PROT_READ, MAP_SHARED, fd, 0);
  if (p == MAP_FAILED) {
    note = fmt::format("cannot map {}: {}", file.string(), std::strerror(errno));
    ::close(fd);
    return std::nullopt;
  }
  // The descriptor stays open with the mapping: it is the file that was checked, whatever
  // later happens to its name (another session's rename, the size limit's removal).
  std::shared_ptr<const void> mapping(p, [size, fd](const void* q) {
    ::munmap(const_cast<void*>(q), size);
    ::close(fd);
  });
  const std::span<const std::byte> bytes(static_cast<const std::byte*>(p), size);
  std::string bad = collision::checkModel(bytes, collision::ModelCheck::kDeep);
  if (bad.empty()) {
    collision::ModelHeader h;
    std::memcpy(&h, bytes.data(), sizeof(h));
    if (h.geometry_hash != hash) bad = "it holds the model of another scene";
  }
  if (!bad.empty()) {
    note = fmt::format("cached collision model {} refused ({}); rebuilding", file.string(), bad);
    std::error_code ec;
    fs::remove(file, ec);
    return std::nullopt;
  }
  markUsed(file);
  release(bytes);
  return Mapped{bytes, std::move(mapping), file, fd};
}

void markUsed(const fs::path& entry) {
  std::error_code ec;  // a folder we may not write in keeps the old time: only the order suffers
  fs::last_write_time(entry, fs::file_time_type::clock::now(), ec);
}

void release(std::span<const std::byte> bytes) {
  // madvise wants a page-aligned start; the partial pages at either end stay.
  const auto page = static_cast<std::uintptr_t>(::sysconf(_SC_PAGESIZE));
  const auto begin = reinterpret_cast<std::uintptr_t>(bytes.data());
  const std::uintptr_t first = (begin + page - 1) / page * page;
  const std::uintptr_t last = (begin + bytes.size()) / page * page;
  // Advice only: a refusal leaves the pages resident, which is merely what it was.
  if (last > first) (void)::madvise(reinterpret_cast<void*>(first), last - first, MADV_DONTNEED);
}

bool storeEntry(const fs::path& dir, const std::string& name,
                std::span<const std::span<const std::byte>> pieces, std::string& note,
                std::uint64_t max_bytes) {
  note.clear();
  if (dir.empty()) return false;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) {
    note = fmt::format("cannot create {}: {}", dir.string(), ec.message());
    return false;
  }
  removeOrphans(dir);
  const fs::path file = dir / name;
  const fs::path tmp = dir / fmt::format(".{}.{}.{}.tmp", name, ::getpid(), std::random_device{}());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) {
    note = fmt::format("cannot write in {}: {}", dir.string(), std::strerror(errno));
    return false;
  }
  bool written = true;
  for (const auto piece : pieces) {
    std::size_t done = 0;
    while (done < piece.size()) {
      const ssize_t n = ::write(fd, piece.data() + done, piece.size() - done);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) break;
      done += static_cast<std::size_t>(n);
    }
    if (done != piece.size()) {
      written = false;
      break;
    }
  }
  written = written && ::fsync(fd) == 0;
  const int write_errno = errno;
  ::close(fd);
  if (!written) {
    note = fmt::format("cannot write {}: {}", tmp.string(), std::strerror(write_errno));
    fs::remove(tmp, ec);
    return false;
  }
  fs::rename(tmp, file, ec);
  if (ec) {
    note = fmt::format("cannot rename into {}: {}", file.string(), ec.message());
    fs::remove(tmp, ec);
    return false;
  }
  pruneToSize(dir, file, max_bytes);
  return true;
}

bool store(const fs::path& dir, std::uint64_t hash, std::span<const std::byte> model,
           std::string& note, std::uint64_t max_bytes) {
  const std::span<const std::byte> pieces[] = {model};
  return storeEntry(dir, fileFor(dir, hash).filename().string(), pieces, note, max_bytes);
}

}  // namespace mkp::model_cache
