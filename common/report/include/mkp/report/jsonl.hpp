#pragma once
// Reading the server's JSON-lines files (the trajectory). The server writes whole lines only, but
// a crash can still cut the last write short (the kernel stops a write at a page boundary when
// the process is killed), so every reader goes through here and drops a torn tail.

#include <filesystem>
#include <string>
#include <vector>

namespace mkp::report {

/// The file's complete lines, without their '\n'; a last line that lacks its '\n' is dropped.
/// Throws std::runtime_error naming the file when it cannot be read.
std::vector<std::string> readCompleteLines(const std::filesystem::path& file);

}  // namespace mkp::report
