# libFuzzer targets, one per tests/fuzz/<name>.cpp, built as tests/fuzz_<name>
# (clang only; see .ci/fuzz.sh). Added from tests/ or, when the test suite is
# off, straight from the top level.
file(GLOB HEIGHTFACE_FUZZ_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(src ${HEIGHTFACE_FUZZ_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(fuzz_${name} ${src})
  target_link_libraries(fuzz_${name} PRIVATE heightface_model -fsanitize=fuzzer)
  set_target_properties(fuzz_${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
endforeach()
