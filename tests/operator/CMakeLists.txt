# The operator input: pure core, replay format, device paths (fake spacenavd, uinput), sessions.
mkp_gtest(operator_core_test SOURCES operator_core_test.cpp LIBS mkp::operator_core)
mkp_gtest(operator_event_log_test SOURCES operator_event_log_test.cpp LIBS mkp::operator_core)
mkp_gtest(operator_spnav_test SOURCES operator_spnav_test.cpp LIBS mkp::operator_devices)
mkp_gtest(operator_evdev_test SOURCES operator_evdev_test.cpp LIBS mkp::operator_devices PkgConfig::LIBEVDEV)
mkp_gtest(operator_session_test SOURCES operator_session_test.cpp LIBS nlohmann_json::nlohmann_json)
# The session tests start the processes they exercise.
get_property(agent_targets GLOBAL PROPERTY MKP_AGENT_TARGETS)
add_dependencies(operator_session_test operator_input blackboard_server probe_agent ${agent_targets})
# Fallback for MKP_SOURCE_DIR when the environment does not carry it.
foreach(t operator_core_test operator_session_test)
  target_compile_definitions(${t} PRIVATE MKP_OPTEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()
