// guardedMain: the programs' answer to what escapes their work (tests/runtime/bad_input_test.cpp
// checks it through the real programs; here the case none of them can be made to throw).
#include "mkp/process_main/process_main.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

namespace mkp::process_main {
namespace {

int returnsArgc(int argc, char**) { return argc; }
int throwsStd(int, char**) { throw std::invalid_argument("bad --rate"); }
int throwsInt(int, char**) { throw 7; }

int guarded(int (*run)(int, char**), std::string& err) {
  char name[] = "prog";
  char* argv[] = {name, nullptr};
  ::testing::internal::CaptureStderr();
  const int code = guardedMain("prog", 1, argv, run);
  err = ::testing::internal::GetCapturedStderr();
  return code;
}

TEST(GuardedMain, ReturnsWhatTheWorkReturns) {
  std::string err;
  EXPECT_EQ(guarded(returnsArgc, err), 1);
  EXPECT_EQ(err, "");
}

TEST(GuardedMain, AnExceptionIsOneLineNamingTheProgramAndExit2) {
  std::string err;
  EXPECT_EQ(guarded(throwsStd, err), 2);
  EXPECT_EQ(err, "prog: bad --rate\n");
  EXPECT_EQ(guarded(throwsInt, err), 2);
  EXPECT_EQ(err, "prog: unknown error\n");
}

}  // namespace
}  // namespace mkp::process_main
