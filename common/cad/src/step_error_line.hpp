#pragma once
// How the reader's files (step_file.cpp, step_tessellate.cpp, step_reader_process.cpp) word a
// StepError, in one place: what() is one line "<file>: <problem>", whichever process found it.

#include <fmt/format.h>

#include <filesystem>
#include <string>

#include "mkp/cad/step_file.hpp"

namespace mkp::cad::detail {

/// "<file>: <problem>" on one line: what StepError says, here or from the reader's child.
inline std::string errorLine(const std::filesystem::path& file, const std::string& problem) {
  std::string line = fmt::format("{}: {}", file.string(), problem);
  for (char& c : line) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  return line;
}

[[noreturn]] inline void fail(const std::filesystem::path& file, const std::string& problem) {
  throw StepError(errorLine(file, problem));
}

}  // namespace mkp::cad::detail
