# The elementary agents. Each folder agents/NAME/ holds NAME_core.{hpp,cpp} (the agent: a class
# with a static factory `make(const mkp::agent::Context&)`, see mkp/agent/agent.hpp) and a
# CMakeLists.txt with ONE call:
#
#   mkp_agent(NAME CLASS <C++ class> [ORDER n] [RATE n] [PAUSED] [NOT_DEFAULT] [VERSION v]
#             [DESCRIPTION "text for --help"] [LIBS extra libraries] [SOURCES more .cpp files])
#
# From that call the build makes the core library mkp::NAME_core, the process NAME in build/bin
# (a generated main around mkp::runtime::runAgent), and, for every agent not marked NOT_DEFAULT:
# its entry in the default agent set (build/<preset>/bin/default_set.json, in ORDER: the order of
# the registry, hence of the master's sum) and in the in-process table (mkp::agents_in_process).
# Tests and benchmarks that run agent processes depend on MKP_AGENT_TARGETS.
set(MKP_AGENTS_DIR ${CMAKE_CURRENT_SOURCE_DIR} CACHE INTERNAL "")

function(mkp_agent name)
  cmake_parse_arguments(A "PAUSED;NOT_DEFAULT" "CLASS;ORDER;RATE;VERSION;DESCRIPTION" "LIBS;SOURCES" ${ARGN})
  if(NOT A_CLASS)
    message(FATAL_ERROR "mkp_agent(${name}): CLASS is required")
  endif()
  foreach(opt ORDER:1000 RATE:1 VERSION:1.0 DESCRIPTION:${name})
    string(REPLACE ":" ";" kv ${opt})
    list(GET kv 0 key)
    list(GET kv 1 value)
    if(NOT DEFINED A_${key})
      set(A_${key} ${value})
    endif()
  endforeach()
  add_library(mkp_${name}_core STATIC ${name}_core.cpp ${A_SOURCES})
  add_library(mkp::${name}_core ALIAS mkp_${name}_core)
  target_include_directories(mkp_${name}_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(mkp_${name}_core PUBLIC mkp::agent mkp::task ${A_LIBS} PRIVATE mkp::options)

  set(MKP_AGENT_NAME ${name})
  set(MKP_AGENT_HEADER ${name}_core.hpp)
  set(MKP_AGENT_CLASS ${A_CLASS})
  set(MKP_AGENT_VERSION ${A_VERSION})
  set(MKP_AGENT_DESCRIPTION ${A_DESCRIPTION})
  configure_file(${MKP_AGENTS_DIR}/agent_main.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/${name}_main.cpp @ONLY)
  add_executable(${name} ${CMAKE_CURRENT_BINARY_DIR}/${name}_main.cpp)
  target_link_libraries(${name} PRIVATE mkp_${name}_core mkp::agent_runtime mkp::options)
  mkp_executable(${name})
  set_property(GLOBAL APPEND PROPERTY MKP_AGENT_TARGETS ${name})
  if(NOT A_NOT_DEFAULT)
    set(paused false)
    if(A_PAUSED)
      set(paused true)
    endif()
    # Zero-padded order first, so that sorting the list sorts by ORDER.
    string(LENGTH "${A_ORDER}" len)
    math(EXPR pad "8 - ${len}")
    string(REPEAT "0" ${pad} zeros)
    set_property(GLOBAL APPEND PROPERTY MKP_DEFAULT_AGENTS
      "${zeros}${A_ORDER}|${name}|${A_RATE}|${paused}|${A_CLASS}")
  endif()
endfunction()

# Every folder with a CMakeLists.txt is an agent (in_process, the replica, comes last).
file(GLOB children LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*)
list(SORT children)
foreach(dir ${children})
  if(NOT dir STREQUAL "in_process" AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()

# The default agent set and the in-process table, from the registrations above.
get_property(registered GLOBAL PROPERTY MKP_DEFAULT_AGENTS)
list(SORT registered)
set(set_entries "")
set(table_includes "")
set(table_entries "")
set(core_targets "")
foreach(entry ${registered})
  string(REPLACE "|" ";" fields "${entry}")
  list(GET fields 1 name)
  list(GET fields 2 rate)
  list(GET fields 3 paused)
  list(GET fields 4 class)
  if(set_entries)
    string(APPEND set_entries ",\n")
  endif()
  string(APPEND set_entries
    "    {\"name\": \"${name}\", \"binary\": \"${name}\", \"rate\": ${rate}, \"paused\": ${paused}, \"args\": []}")
  string(APPEND table_includes "#include \"${name}_core.hpp\"\n")
  string(APPEND table_entries "      {\"${name}\", ${rate}, ${paused}, &${class}::make},\n")
  list(APPEND core_targets mkp::${name}_core)
endforeach()
file(GENERATE OUTPUT ${MKP_BIN_DIR}/default_set.json
  CONTENT "{\n  \"agents\": [\n${set_entries}\n  ]\n}\n")
set_property(GLOBAL PROPERTY MKP_DEFAULT_AGENT_CORES ${core_targets})
set(MKP_AGENT_TABLE_INCLUDES ${table_includes})
set(MKP_AGENT_TABLE_ENTRIES ${table_entries})
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/in_process/agent_table.cpp.in
  ${CMAKE_CURRENT_BINARY_DIR}/in_process/agent_table.cpp @ONLY)
add_subdirectory(in_process)
