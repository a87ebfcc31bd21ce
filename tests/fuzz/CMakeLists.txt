# The readers behind the fuzz targets (targets.cpp, see targets.h): linked into
# every libFuzzer target and into heightface_tests, which replays the corpus.
add_library(heightface_fuzz_readers STATIC targets.cpp)
target_link_libraries(heightface_fuzz_readers PUBLIC heightface_model PRIVATE heightface_warnings)
# The fuzz targets and the replay name targets.h from the repository root.
target_include_directories(heightface_fuzz_readers PUBLIC ${PROJECT_SOURCE_DIR})

# libFuzzer targets, one per tests/fuzz/<name>.cpp, built as tests/fuzz_<name>
# (clang only; see .ci/fuzz.sh). Added from tests/ or, when the test suite is
# off, straight from the top level.
if(HEIGHTFACE_BUILD_FUZZERS)
  target_compile_options(heightface_fuzz_readers PRIVATE -fsanitize=fuzzer-no-link)
  file(GLOB HEIGHTFACE_FUZZ_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
  list(REMOVE_ITEM HEIGHTFACE_FUZZ_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/targets.cpp)
  foreach(src ${HEIGHTFACE_FUZZ_SOURCES})
    get_filename_component(name ${src} NAME_WE)
    add_executable(fuzz_${name} ${src})
    target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer-no-link)
    target_link_libraries(fuzz_${name} PRIVATE heightface_fuzz_readers -fsanitize=fuzzer)
    set_target_properties(fuzz_${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
  endforeach()
endif()
