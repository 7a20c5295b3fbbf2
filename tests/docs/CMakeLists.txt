# The docs' commands (README.md, docs/*.md): every script and program they name exists, every
# option they use is in that program's --help, every repository path they name exists, every
# link and anchor resolves, and the blocks marked <!-- docs-check: run --> run for real. The docs
# name the benchmarks too, so the check needs a build that has them.
if(MKP_BUILD_BENCH)
  find_package(Python3 REQUIRED COMPONENTS Interpreter)
  add_test(NAME docs_Commands
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_docs.py
                   --root ${PROJECT_SOURCE_DIR} --bin ${MKP_BIN_DIR})
  set_tests_properties(docs_Commands PROPERTIES TIMEOUT 120)
endif()
