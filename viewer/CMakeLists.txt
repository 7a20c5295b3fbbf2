# mkp_viewer: the browser view of a session (three.js scene + master agent window), served by a
# small Boost.Beast HTTP/WebSocket server that maps the session's blackboard read-only.
# The page's files are served from this folder (web/) and three.js from node_modules (npm ci
# here; scripts/setup.sh does it): paths are compiled in, --web-root overrides them.
find_package(Threads REQUIRED)

# mkp::task lives in common/ but the common/ list does not name it (yet): agents/ adds it; be safe.
if(NOT TARGET mkp_task)
  add_subdirectory(${PROJECT_SOURCE_DIR}/common/task ${CMAKE_BINARY_DIR}/common/task)
endif()

# The pure parts (scene encoding, state frames, origin and file policy): tested without sockets.
add_library(mkp_viewer_core
  src/scene_codec.cpp
  src/state_frame.cpp
  src/web_policy.cpp)
add_library(mkp::viewer_core ALIAS mkp_viewer_core)
target_include_directories(mkp_viewer_core PUBLIC include)
target_link_libraries(mkp_viewer_core
  PUBLIC mkp::blackboard mkp::board_scene mkp::state_json mkp::task mkp::comfort mkp::manikin nlohmann_json::nlohmann_json
  PRIVATE fmt::fmt mkp::options)

# The network side (Beast), the sampler and the command worker.
add_library(mkp_viewer_server
  src/web_server.cpp
  src/sampler.cpp
  src/commands.cpp)
add_library(mkp::viewer_server ALIAS mkp_viewer_server)
target_include_directories(mkp_viewer_server PUBLIC include)
target_link_libraries(mkp_viewer_server
  PUBLIC mkp::viewer_core mkp::control Boost::headers Threads::Threads
  PRIVATE fmt::fmt mkp::options)

add_executable(mkp_viewer src/main.cpp)
target_compile_definitions(mkp_viewer PRIVATE
  MKP_VIEWER_WEB_DIR="${CMAKE_CURRENT_SOURCE_DIR}/web"
  MKP_VIEWER_NODE_MODULES="${CMAKE_CURRENT_SOURCE_DIR}/node_modules")
target_link_libraries(mkp_viewer PRIVATE mkp::viewer_server mkp::process_main CLI11::CLI11 fmt::fmt
  mkp::options)
mkp_executable(mkp_viewer)
