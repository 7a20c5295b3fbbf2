// Writes one of the test STEP fixtures (step_fixtures.hpp); the shipped scenes/cad/shelf_room.step
// is made with `write_step_fixture shelf_room scenes/cad/shelf_room.step`, and
// scenes/cad/lower_fuselage.step with `write_step_fixture lower_fuselage
// scenes/cad/lower_fuselage.step`.
#include <cstdio>
#include <exception>
#include <string>

#include "step_fixtures.hpp"

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: write_step_fixture shelf_room|bay|lower_fuselage OUT.step\n");
    return 2;
  }
  const std::string what = argv[1];
  try {
    if (what == "shelf_room") {
      mkp::testing::writeShelfRoom(argv[2]);
    } else if (what == "bay") {
      mkp::testing::writeBay(argv[2]);
    } else if (what == "lower_fuselage") {
      mkp::testing::writeLowerFuselage(argv[2]);
    } else {
      std::fprintf(stderr,
                   "write_step_fixture: unknown fixture '%s' (shelf_room, bay, lower_fuselage)\n",
                   argv[1]);
      return 2;
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "write_step_fixture: %s\n", e.what());
    return 1;
  }
  return 0;
}
