#include "mkp/blackboard/segment.hpp"

#include <fmt/format.h>
#include <sys/statvfs.h>

#include <algorithm>
#include <boost/interprocess/file_mapping.hpp>
#include <boost/interprocess/mapped_region.hpp>
#include <boost/interprocess/shared_memory_object.hpp>
#include <cstring>
#include <limits>

namespace mkp::bb {

namespace bip = boost::interprocess;

namespace {
// (std::regex trips GCC 12's -Wmaybe-uninitialized under the sanitizers; this is simpler anyway.)
bool nameChar(char c) {
  return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' ||
         c == '.' || c == '-';
}
}  // namespace

void validateSessionName(const std::string& session) {
  const bool ok = !session.empty() && session.size() <= 48 && session != "." && session != ".." &&
                  std::all_of(session.begin(), session.end(), nameChar);
  if (!ok) {
    throw BlackboardError(ErrorCode::kBadSessionName,
                          "session name '" + session +
                              "' is invalid: use 1 to 48 characters among A-Z a-z 0-9 _ . -");
  }
}

std::string stateSegmentName(const std::string& session) { return "mkp." + session + ".state"; }
std::string mboxSegmentName(const std::string& session) { return "mkp." + session + ".mbox"; }
std::string modelSegmentName(const std::string& session) { return "mkp." + session + ".model"; }

struct Segment::Impl {
  std::string name;
  bool is_file = false;
  bip::shared_memory_object shm;
  bip::file_mapping file;
  bip::mapped_region region;
};

Segment::Segment(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Segment::Segment(Segment&&) noexcept = default;
Segment& Segment::operator=(Segment&& other) noexcept {
  if (this != &other) {
    if (impl_ && remove_on_destroy_) remove(impl_->name);
    impl_ = std::move(other.impl_);
    remove_on_destroy_ = other.remove_on_destroy_;
    other.remove_on_destroy_ = false;
  }
  return *this;
}
Segment::~Segment() {
  if (impl_ && remove_on_destroy_) remove(impl_->name);
}

Segment Segment::create(const std::string& name, std::size_t size) {
  auto impl = std::make_unique<Impl>();
  impl->name = name;
  try {
    bip::permissions owner_only(0600);
    impl->shm =
        bip::shared_memory_object(bip::create_only, name.c_str(), bip::read_write, owner_only);
    // A segment's pages are taken as they are written; a full /dev/shm would then kill the
    // writer with SIGBUS halfway: refuse up front, with what is needed and what is free.
    struct statvfs fs {};
    const double free_bytes =
        ::statvfs("/dev/shm", &fs) == 0
            ? static_cast<double>(fs.f_bavail) * static_cast<double>(fs.f_frsize)
            : std::numeric_limits<double>::infinity();
    if (free_bytes < static_cast<double>(size)) {
      remove(name);
      throw BlackboardError(
          ErrorCode::kSystem,
          fmt::format("cannot create shared memory segment /dev/shm/{}: it needs {:.1f} MB and "
                      "/dev/shm has {:.1f} MB free",
                      name, static_cast<double>(size) / 1e6, free_bytes / 1e6));
    }
    impl->shm.truncate(static_cast<bip::offset_t>(size));
    impl->region = bip::mapped_region(impl->shm, bip::read_write);
  } catch (const bip::interprocess_exception& e) {
    if (e.get_error_code() != bip::already_exists_error) remove(name);
    throw BlackboardError(e.get_error_code() == bip::already_exists_error ? ErrorCode::kSessionLive
                                                                          : ErrorCode::kSystem,
                          "cannot create shared memory segment /dev/shm/" + name + ": " + e.what());
  }
  // No zeroing: the object is new (create_only), so the kernel gives it zero pages, each taken
  // only when written. Zeroing it here made the whole model resident while the arrays it is
  // written from still were (+170 MB at 3 M triangles).
  Segment seg(std::move(impl));
  seg.remove_on_destroy_ = true;
  return seg;
}

Segment Segment::open(const std::string& name, Access access) {
  auto impl = std::make_unique<Impl>();
  impl->name = name;
  const auto mode = access == Access::kReadOnly ? bip::read_only : bip::read_write;
  try {
    impl->shm = bip::shared_memory_object(bip::open_only, name.c_str(), mode);
    // Its creator sizes a new object just after making it: an empty one is being made.
    bip::offset_t size = 0;
    if (impl->shm.get_size(size) && size == 0) {
      throw BlackboardError(ErrorCode::kStarting,
                            "shared memory segment /dev/shm/" + name + " is still being made");
    }
    impl->region = bip::mapped_region(impl->shm, mode);
  } catch (const bip::interprocess_exception& e) {
    const bool absent = e.get_error_code() == bip::not_found_error;
    throw BlackboardError(absent ? ErrorCode::kNoSession : ErrorCode::kSystem,
                          "cannot open shared memory segment /dev/shm/" + name + ": " + e.what());
  }
  return Segment(std::move(impl));
}

Segment Segment::mapFile(const std::string& path) {
  auto impl = std::make_unique<Impl>();
  impl->name = path;
  impl->is_file = true;
  try {
    impl->file = bip::file_mapping(path.c_str(), bip::read_only);
    impl->region = bip::mapped_region(impl->file, bip::read_only);
  } catch (const bip::interprocess_exception& e) {
    const bool absent = e.get_error_code() == bip::not_found_error;
    throw BlackboardError(absent ? ErrorCode::kNoSession : ErrorCode::kSystem,
                          "cannot map " + path + ": " + e.what());
  }
  return Segment(std::move(impl));
}

bool Segment::exists(const std::string& name) {
  try {
    bip::shared_memory_object shm(bip::open_only, name.c_str(), bip::read_only);
    return true;
  } catch (const bip::interprocess_exception&) {
    return false;
  }
}

void Segment::remove(const std::string& name) { bip::shared_memory_object::remove(name.c_str()); }

void* Segment::data() const { return impl_->region.get_address(); }
std::size_t Segment::size() const { return impl_->region.get_size(); }
const std::string& Segment::name() const { return impl_->name; }
std::string Segment::where() const {
  return impl_->is_file ? impl_->name : "/dev/shm/" + impl_->name;
}

}  // namespace mkp::bb
