// The viewer's WebSocket side: a valid upgrade, then the input as raw client frames (masked or
// not, any opcode, fragments, control frames, oversize messages) -> Beast's frame parser and the
// viewer's message handling (JSON commands to the real executor). See viewer_client.hpp.
#include "fuzz_support.hpp"
#include "viewer_client.hpp"

namespace {

std::string upgrade() {
  return "GET /ws HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(mkp::fuzz::viewer().port()) +
         "\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
         "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n\r\n";
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  (void)mkp::fuzz::viewer();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string head = upgrade();
  (void)mkp::fuzz::viewer().exchange(head + std::string(mkp::fuzz::asText(data, size)));
  return 0;
}
