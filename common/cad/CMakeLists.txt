# STEP assemblies -> named triangle meshes through OpenCASCADE. OCCT stays private: no OCCT type
# in the public header, its include directory and libraries are PRIVATE.

# OCCT toolkits used by the project, as one interface target. Debian's OCCT CMake targets list
# /usr/lib/x86_64-linux-gnu/libtbb.so, which only libtbb-dev provides (libocct-*-dev does not
# depend on it), so the toolkits' shared libraries are linked directly: they carry their own
# dependencies (TBB included). OCCT's headers trip -Wdeprecated-declarations (std::iterator):
# they are included as system headers.
set(MKP_OCCT_TOOLKITS TKXDESTEP TKXCAF TKVCAF TKLCAF TKCAF TKCDF TKSTEP TKSTEP209 TKSTEPAttr
    TKSTEPBase TKXSBase TKShHealing TKMesh TKPrim TKTopAlgo TKGeomAlgo TKBRep TKGeomBase TKG3d
    TKG2d TKMath TKernel)
set(MKP_OCCT_LIBRARIES "")
foreach(tk IN LISTS MKP_OCCT_TOOLKITS)
  find_library(MKP_OCCT_${tk} ${tk} HINTS ${OpenCASCADE_LIBRARY_DIR} REQUIRED)
  list(APPEND MKP_OCCT_LIBRARIES ${MKP_OCCT_${tk}})
endforeach()
add_library(mkp_occt INTERFACE)
add_library(mkp::occt ALIAS mkp_occt)
target_include_directories(mkp_occt SYSTEM INTERFACE ${OpenCASCADE_INCLUDE_DIR})
target_link_libraries(mkp_occt INTERFACE ${MKP_OCCT_LIBRARIES})

# step_file.cpp (loadStep) uses the reader process, which runs step_tessellate.cpp (OCCT) in a
# child; all three use the cache, which knows only parts (mkp/cad/step_part.hpp).
add_library(mkp_cad
  src/step_file.cpp
  src/step_reader_process.cpp
  src/step_tessellate.cpp
  src/step_cache.cpp
)
add_library(mkp::cad ALIAS mkp_cad)
target_include_directories(mkp_cad PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(mkp_cad
  PUBLIC mkp::mesh
  PRIVATE mkp::occt fmt::fmt mkp::options)
