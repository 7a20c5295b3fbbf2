// The viewer's HTTP side (viewer/src/web_server.cpp over Boost.Beast): raw bytes from a client
// -> requests, Host / Origin checks, file table, /stats.json, upgrades. See viewer_client.hpp.
#include "fuzz_support.hpp"
#include "viewer_client.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  (void)mkp::fuzz::viewer();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  (void)mkp::fuzz::viewer().exchange(mkp::fuzz::asText(data, size));
  return 0;
}
