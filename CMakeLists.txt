cmake_minimum_required(VERSION 3.22)
project(Heightface VERSION 0.1.0 LANGUAGES CXX C)

# Release by default: the pipeline is numeric and slow without optimisation.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(HEIGHTFACE_BUILD_TESTS "Build the test suite" ${PROJECT_IS_TOP_LEVEL})
option(HEIGHTFACE_BUILD_BENCHMARKS "Build the benchmarks (needs Google Benchmark)" ${PROJECT_IS_TOP_LEVEL})
option(HEIGHTFACE_BUILD_FUZZERS "Build libFuzzer targets (needs clang)" OFF)
option(HEIGHTFACE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(HEIGHTFACE_BUILD_GUI "Build the GUI and the GL engine" ON)

# The fuzzers need the sanitizers (one clang build serves both the sanitizer
# run of the test suite and the fuzzers, see .ci/sanitize.sh).
if(HEIGHTFACE_BUILD_FUZZERS)
  set(HEIGHTFACE_SANITIZE ON)
endif()
if(HEIGHTFACE_SANITIZE)
  # UBSan without its per-access checks (alignment, null, vptr, object-size):
  # ASan already reports a null or out-of-object access, and these checks on
  # every Eigen access cost a third of the instrumented compile time.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize=alignment,null,vptr,object-size
                      -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
# Build type Sanitize (.ci/sanitize.sh): the flags of CMAKE_CXX_FLAGS_SANITIZE
# (-O0: instrumented code compiles twice as fast) for the tests and the CLI,
# the numeric library at -O1 (model/CMakeLists.txt) so the tests run fast.
set(HEIGHTFACE_SANITIZE_MODEL_OPT -O1 CACHE STRING "Optimisation of heightface_model in a Sanitize build")

# Warnings for our own targets only (third-party headers are included as SYSTEM).
add_library(heightface_warnings INTERFACE)
target_compile_options(heightface_warnings INTERFACE -Wall -Wextra -Wpedantic -Wno-unused-parameter)

# Every external library as one target, hf::<name> (third_party/CMakeLists.txt).
add_subdirectory(third_party)

# Precompiled headers: the system headers nearly every source includes
# (the standard library's most used, Eigen, OpenCV, nlohmann::json; Catch2 for
# the tests), parsed once per target instead of once per file: about 4 s of
# every file's compile. CI builds twice from nothing (release, sanitizers).
option(HEIGHTFACE_PCH "Precompile the common system headers" ON)
function(heightface_pch target)
  if(HEIGHTFACE_PCH)
    target_precompile_headers(${target} PRIVATE <algorithm> <cmath> <filesystem> <string>
      <vector> <Eigen/Core> <Eigen/Geometry> <opencv2/core.hpp> <opencv2/imgproc.hpp>
      <nlohmann/json.hpp> ${ARGN})
  endif()
endfunction()

# Include roots. Sources name headers from the repository root
# ("model/scan/mesh_io.h"), but no target gets the whole root: each library
# publishes only its own folder, through a directory under the build tree that
# holds a link to it (include/<target>/<folder> -> source folder). A header of
# a library a target does not link is then not found at all, so a wrong
# dependency is a compile error, not a habit.
function(heightface_include_root target folder)
  set(root ${PROJECT_BINARY_DIR}/include/${target})
  get_filename_component(parent ${root}/${folder} DIRECTORY)
  file(MAKE_DIRECTORY ${parent})
  file(CREATE_LINK ${PROJECT_SOURCE_DIR}/${folder} ${root}/${folder} SYMBOLIC)
  get_target_property(type ${target} TYPE)
  if(type STREQUAL "EXECUTABLE")
    target_include_directories(${target} PRIVATE ${root})
  else()
    target_include_directories(${target} PUBLIC ${root})
  endif()
endfunction()

# The layer rules the link graph cannot see (system headers are visible to
# every target): fails the configure when a file under <folder> includes a
# header matching <regex>.
function(heightface_forbid_includes folder regex why)
  file(GLOB_RECURSE files CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/${folder}/*.h
       ${PROJECT_SOURCE_DIR}/${folder}/*.cpp)
  foreach(file IN LISTS files)
    file(STRINGS ${file} hits REGEX "^[ \t]*#[ \t]*include[ \t]*[<\"](${regex})")
    if(hits)
      file(RELATIVE_PATH rel ${PROJECT_SOURCE_DIR} ${file})
      message(FATAL_ERROR "${rel}: ${hits}: ${why}")
    endif()
  endforeach()
endfunction()

add_subdirectory(model)
if(HEIGHTFACE_BUILD_GUI)
  add_subdirectory(engine)
endif()
add_subdirectory(app)

# tests/ also holds the libFuzzer targets (tests/fuzz).
if(HEIGHTFACE_BUILD_TESTS OR HEIGHTFACE_BUILD_FUZZERS)
  enable_testing()
  add_subdirectory(tests)
endif()
