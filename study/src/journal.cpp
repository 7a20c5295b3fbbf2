#include "mkp/study/journal.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace mkp::study {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

void writeAll(int fd, const std::string& text, const fs::path& path) {
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0)
      throw std::runtime_error(
          fmt::format("{}: cannot write: {}", path.string(), std::strerror(errno)));
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0) {
    throw std::runtime_error(
        fmt::format("{}: fsync failed: {}", path.string(), std::strerror(errno)));
  }
}

}  // namespace

Journal Journal::open(const fs::path& dir, const std::string& study_name,
                      const std::string& fingerprint, std::size_t jobs, bool resume) {
  Journal j;
  j.path_ = dir / "journal.jsonl";
  std::error_code ec;
  const bool exists = fs::exists(j.path_, ec);
  if (exists && !resume) {
    throw std::runtime_error(fmt::format(
        "{}: a study journal is already there: add --resume to finish that study, or choose "
        "another --out",
        j.path_.string()));
  }
  std::size_t keep = 0;  // bytes of whole, valid lines
  if (exists) {
    std::ifstream in(j.path_, std::ios::binary);
    std::stringstream buffer;
    buffer << in.rdbuf();
    const std::string text = buffer.str();
    std::size_t pos = 0, line_no = 0;
    while (pos < text.size()) {
      const std::size_t nl = text.find('\n', pos);
      if (nl == std::string::npos) break;  // torn last line (killed inside the write): dropped
      ++line_no;
      const json entry = json::parse(text.substr(pos, nl - pos), nullptr, false);
      const bool last = nl + 1 >= text.size();
      if (entry.is_discarded() || !entry.is_object()) {
        if (last) break;  // a torn line that happens to end in a newline: dropped too
        throw std::runtime_error(fmt::format(
            "{}: line {}: not a journal entry (the file is damaged)", j.path_.string(), line_no));
      }
      if (line_no == 1) {
        if (entry.value("fingerprint", "") != fingerprint || entry.value("jobs", 0ul) != jobs) {
          throw std::runtime_error(fmt::format(
              "{}: line 1: the journal belongs to another study ('{}', {} jobs, fingerprint {}), "
              "not to this one ('{}', {} jobs, fingerprint {}): choose another --out",
              j.path_.string(), entry.value("study", ""), entry.value("jobs", 0ul),
              entry.value("fingerprint", ""), study_name, jobs, fingerprint));
        }
      } else {
        const auto index = entry.value("job", jobs);
        if (index >= jobs) {
          throw std::runtime_error(
              fmt::format("{}: line {}: job index out of range", j.path_.string(), line_no));
        }
        j.done_.emplace(index, entry);  // a job is never written twice; if it were, the first wins
      }
      pos = nl + 1;
      keep = pos;
    }
  } else if (resume) {
    throw std::runtime_error(fmt::format(
        "{}: no journal to resume (run the study without --resume first)", j.path_.string()));
  }

  fs::create_directories(dir, ec);
  j.fd_ = ::open(j.path_.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (j.fd_ < 0) {
    throw std::runtime_error(
        fmt::format("{}: cannot open: {}", j.path_.string(), std::strerror(errno)));
  }
  // Drop a torn tail so the next entry starts on a line of its own.
  if (::ftruncate(j.fd_, static_cast<off_t>(keep)) != 0) {
    throw std::runtime_error(
        fmt::format("{}: cannot truncate: {}", j.path_.string(), std::strerror(errno)));
  }
  if (keep == 0) {
    const json header = {
        {"study", study_name}, {"fingerprint", fingerprint}, {"jobs", jobs}, {"format", 1}};
    writeAll(j.fd_, header.dump() + "\n", j.path_);
    // The new file's directory entry too, so a crash cannot lose the journal itself.
    const int d = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (d >= 0) {
      ::fsync(d);
      ::close(d);
    }
  }
  return j;
}

Journal::Journal(Journal&& o) noexcept
    : path_(std::move(o.path_)), fd_(o.fd_), done_(std::move(o.done_)) {
  o.fd_ = -1;
}
Journal& Journal::operator=(Journal&& o) noexcept {
  if (this != &o) {
    if (fd_ >= 0) ::close(fd_);
    path_ = std::move(o.path_);
    fd_ = o.fd_;
    done_ = std::move(o.done_);
    o.fd_ = -1;
  }
  return *this;
}
Journal::~Journal() {
  if (fd_ >= 0) ::close(fd_);
}

void Journal::append(const json& entry) {
  // One write() of the whole line: O_APPEND makes it land at the end in one piece.
  writeAll(fd_, entry.dump() + "\n", path_);
  done_.emplace(entry.at("job").get<std::size_t>(), entry);
}

}  // namespace mkp::study
