# Build settings for our own targets only: every target links mkp::options PRIVATE.
add_library(mkp_options INTERFACE)
add_library(mkp::options ALIAS mkp_options)
target_compile_features(mkp_options INTERFACE cxx_std_20)
target_compile_options(mkp_options INTERFACE -Wall -Wextra $<$<BOOL:${MKP_WERROR}>:-Werror>)
if(MKP_SANITIZE)
  # GCC 12's -Wmaybe-uninitialized gives false positives inside Eigen and libstdc++ once the
  # sanitizers change the optimizer's view (seen in Eigen's DenseStorage and std::regex); the
  # sanitizer build keeps every other warning as an error, the normal builds keep this one too.
  # -g1 after the build type's -g: line tables only, which is what the sanitizers' reports read
  # (file:line of every frame). Full debug info made these builds the larger part of CI's time:
  # manikin.cpp took 93 s under ASan with -g, 53 s with -g1. For a debugger's locals, build the
  # debug preset.
  target_compile_options(mkp_options INTERFACE -fsanitize=${MKP_SANITIZE} -fno-omit-frame-pointer
    -g1 $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
  target_link_options(mkp_options INTERFACE -fsanitize=${MKP_SANITIZE})
  if(MKP_SANITIZE MATCHES "thread")
    # GCC warns that TSan does not model std::atomic_thread_fence. Our fences order plain futex
    # words and seqlock counters whose every access is itself atomic (atomic_ref), so TSan still
    # sees each shared access as atomic; the warning would only say that it cannot use the fence
    # for happens-before, which costs nothing here but possible reports to look at.
    target_compile_options(mkp_options INTERFACE -Wno-tsan)
  endif()
  if(MKP_SANITIZE MATCHES "fuzzer")
    # Under the fuzzer a sanitizer report must end the run (libFuzzer then saves the input).
    target_compile_options(mkp_options INTERFACE -fno-sanitize-recover=all)
  endif()
endif()

# Where the binaries land, so scripts find them at one place per build tree.
set(MKP_BIN_DIR ${CMAKE_BINARY_DIR}/bin)
function(mkp_executable name)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${MKP_BIN_DIR})
endfunction()
