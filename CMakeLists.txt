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

find_package(Eigen3 3.3 REQUIRED CONFIG)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs photo video calib3d)
find_package(OpenMesh CONFIG REQUIRED)
find_package(nlohmann_json 3 REQUIRED CONFIG)
find_package(TinyGLTF CONFIG REQUIRED)
find_package(embree 3 CONFIG REQUIRED)
find_package(TBB CONFIG REQUIRED COMPONENTS tbb)
find_package(Threads REQUIRED)

add_subdirectory(model)
if(HEIGHTFACE_BUILD_GUI)
  find_package(OpenGL REQUIRED COMPONENTS OpenGL EGL)
  find_package(glfw3 CONFIG REQUIRED)
  find_package(glm CONFIG REQUIRED)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
  add_subdirectory(engine)
endif()
add_subdirectory(app)

# tests/ also holds the libFuzzer targets: .ci/fuzz.sh builds them with tests off.
if(HEIGHTFACE_BUILD_TESTS OR HEIGHTFACE_BUILD_FUZZERS)
  enable_testing()
  find_package(Catch2 2 REQUIRED CONFIG)
  include(Catch)
  add_subdirectory(tests)
elseif(HEIGHTFACE_BUILD_FUZZERS)
  add_subdirectory(tests/fuzz)
endif()
