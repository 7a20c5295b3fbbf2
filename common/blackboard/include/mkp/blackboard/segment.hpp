#pragma once
// Move-only RAII handles on the session's shared-memory segments (Boost.Interprocess objects
// mapped at page-aligned addresses; we place our structs ourselves instead of using
// managed_shared_memory, whose construct<T> ignores over-alignment).

#include <cstddef>
#include <memory>
#include <stdexcept>
#include <string>

namespace mkp::bb {

enum class ErrorCode {
  kBadSessionName,
  kNoSession,
  kStarting,  // the session's server is there but has not published its first state yet
  kSessionLive,
  kLayoutMismatch,
  kSystem,
  kRejected,
  kTimeout,
};

/// Every failure at the shared-memory boundary; what() is one line naming the segment or session.
class BlackboardError : public std::runtime_error {
 public:
  BlackboardError(ErrorCode code, const std::string& what)
      : std::runtime_error(what), code_(code) {}
  [[nodiscard]] ErrorCode code() const { return code_; }

 private:
  ErrorCode code_;
};

/// Throws kBadSessionName unless name matches [A-Za-z0-9_.-]{1,48}.
void validateSessionName(const std::string& session);
std::string stateSegmentName(const std::string& session);
std::string mboxSegmentName(const std::string& session);
std::string modelSegmentName(const std::string& session);

class Segment {
 public:
  enum class Access { kReadOnly, kReadWrite };

  /// Creates a new owner-only (0600) segment of `size` zeroed bytes; throws if it exists.
  static Segment create(const std::string& name, std::size_t size);
  /// Opens an existing segment; throws kNoSession when absent.
  static Segment open(const std::string& name, Access access);
  /// Maps a file read-only (a cached collision model); throws kNoSession when absent.
  static Segment mapFile(const std::string& path);
  static bool exists(const std::string& name);
  /// Removes the name (mappings stay valid until unmapped). No error when absent.
  static void remove(const std::string& name);

  Segment(Segment&&) noexcept;
  Segment& operator=(Segment&&) noexcept;
  Segment(const Segment&) = delete;
  Segment& operator=(const Segment&) = delete;
  ~Segment();

  [[nodiscard]] void* data() const;
  [[nodiscard]] std::size_t size() const;
  [[nodiscard]] const std::string& name() const;
  /// Where it is, for messages: "/dev/shm/<name>", or the file's path.
  [[nodiscard]] std::string where() const;
  /// When set, the destructor also removes the name (the server owns its segments).
  void setRemoveOnDestroy(bool remove) { remove_on_destroy_ = remove; }

 private:
  struct Impl;
  explicit Segment(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
  bool remove_on_destroy_ = false;
};

}  // namespace mkp::bb
