#include "mkp/process_main/process_main.hpp"

#include <cstdio>
#include <exception>

namespace mkp::process_main {

int guardedMain(const char* program, int argc, char** argv, int (*run)(int, char**)) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", program, e.what());
  } catch (...) {
    std::fprintf(stderr, "%s: unknown error\n", program);
  }
  return 2;
}

}  // namespace mkp::process_main
