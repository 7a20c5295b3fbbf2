# The environment's collision model cached on disk, keyed by the hash of its inputs: a second load
# of a mock-up, and every study job after the first, maps the model instead of building it.
add_library(mkp_model_cache src/model_cache.cpp)
add_library(mkp::model_cache ALIAS mkp_model_cache)
target_include_directories(mkp_model_cache PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(mkp_model_cache PUBLIC mkp::collision PRIVATE fmt::fmt mkp::options)
