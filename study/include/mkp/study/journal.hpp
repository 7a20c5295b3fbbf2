#pragma once
// The study journal (DIR/journal.jsonl): what makes --resume finish a study killed at any point.
// Line 1 names the study (name, fingerprint, number of jobs); each further line is one job that
// ended, written whole with a single write() on an O_APPEND descriptor and fsync'd before the
// job counts as done. A SIGKILL can therefore only leave a torn last line, which load() drops
// (and truncates away, so the next line starts clean); no job is lost or recorded twice.

#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

namespace mkp::study {

class Journal {
 public:
  /// Opens DIR/journal.jsonl. A new study (resume false) needs no journal there; resume needs
  /// one with the same fingerprint. Throws std::runtime_error with one line otherwise.
  static Journal open(const std::filesystem::path& dir, const std::string& study_name,
                      const std::string& fingerprint, std::size_t jobs, bool resume);
  Journal(Journal&&) noexcept;
  Journal& operator=(Journal&&) noexcept;
  Journal(const Journal&) = delete;
  Journal& operator=(const Journal&) = delete;
  ~Journal();

  /// Jobs already ended (by job index), each the entry appended for it.
  [[nodiscard]] const std::map<std::size_t, nlohmann::json>& done() const { return done_; }
  /// Appends one ended job ({"job": index, ...}) and fsyncs it. Throws on a write error.
  void append(const nlohmann::json& entry);
  [[nodiscard]] const std::filesystem::path& path() const { return path_; }

 private:
  Journal() = default;
  std::filesystem::path path_;
  int fd_ = -1;
  std::map<std::size_t, nlohmann::json> done_;
};

}  // namespace mkp::study
