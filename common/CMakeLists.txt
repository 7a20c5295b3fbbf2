# One small library per concern; a folder joins the build as soon as it has a CMakeLists.txt.
foreach(lib mesh cad scene collision manikin comfort blackboard task agent master control agent_runtime report)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${lib}/CMakeLists.txt)
    add_subdirectory(${lib})
  endif()
endforeach()
