# One small library per concern; a folder joins the build as soon as it has a CMakeLists.txt.
foreach(lib process_main json_reader mesh cad scene state collision model_cache mesh_cache manikin reach arm_path comfort blackboard board_scene state_json task agent master control agent_runtime report gltf_export)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${lib}/CMakeLists.txt)
    add_subdirectory(${lib})
  endif()
endforeach()
