# Tests mirror the source tree: tests/model/<stage>.cpp for model/<stage>/.
# They name their own helpers from the repository root ("tests/helpers.h"), so
# the tests (and only they) have the root on their include path.
include(${Catch2_DIR}/Catch.cmake)
file(GLOB_RECURSE HEIGHTFACE_TEST_SOURCES CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/model/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/app/*.cpp)
# heightface_fuzz_readers (the readers behind the fuzz targets, replayed by
# tests/model/reliability/fuzz_replay.cpp) and, with HEIGHTFACE_BUILD_FUZZERS,
# the libFuzzer targets.
add_subdirectory(fuzz)

# Catch2's main (about 25 s to compile), once for both test programs.
add_library(heightface_catch_main OBJECT main.cpp)
target_link_libraries(heightface_catch_main PRIVATE hf::catch2)
add_executable(heightface_tests $<TARGET_OBJECTS:heightface_catch_main> ${HEIGHTFACE_TEST_SOURCES})
heightface_pch(heightface_tests <catch2/catch.hpp>)
target_include_directories(heightface_tests PRIVATE ${PROJECT_SOURCE_DIR})
# calib3d: the reference projection (cv::projectPoints) of the camera tests.
target_link_libraries(heightface_tests PRIVATE heightface_model heightface_fuzz_readers hf::catch2
                      hf::opencv_calib3d heightface_warnings)
target_compile_definitions(heightface_tests PRIVATE
  HEIGHTFACE_ASSETS_DIR="${PROJECT_SOURCE_DIR}/assets"
  HEIGHTFACE_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}/tmp"
  HEIGHTFACE_CLI_PATH="$<TARGET_FILE:heightface-cli>")
add_dependencies(heightface_tests heightface-cli)
if(TARGET heightface)  # the GUI's UI tests (tests/app/gui_*.cpp) run the binary
  target_compile_definitions(heightface_tests PRIVATE HEIGHTFACE_GUI_PATH="$<TARGET_FILE:heightface>")
  add_dependencies(heightface_tests heightface)
endif()
catch_discover_tests(heightface_tests TEST_PREFIX "model: " PROPERTIES TIMEOUT 600)

if(TARGET heightface_engine)
  file(GLOB_RECURSE HEIGHTFACE_GL_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/engine/*.cpp)
  if(HEIGHTFACE_GL_TEST_SOURCES)
    add_executable(heightface_gl_tests $<TARGET_OBJECTS:heightface_catch_main> ${HEIGHTFACE_GL_TEST_SOURCES})
    target_include_directories(heightface_gl_tests PRIVATE ${PROJECT_SOURCE_DIR})
    target_link_libraries(heightface_gl_tests PRIVATE heightface_engine heightface_model hf::catch2
                          heightface_warnings)
    target_compile_definitions(heightface_gl_tests PRIVATE
      HEIGHTFACE_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}/tmp")
    catch_discover_tests(heightface_gl_tests TEST_PREFIX "engine: "
      PROPERTIES TIMEOUT 600 ENVIRONMENT "MESA_SHADER_CACHE_DIR=${CMAKE_BINARY_DIR}/mesa-cache")
  endif()
endif()

# The GUI's session (app/session/) called directly, on a headless context.
if(TARGET heightface_session)
  file(GLOB HEIGHTFACE_SESSION_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/session/*.cpp)
  add_executable(heightface_session_tests $<TARGET_OBJECTS:heightface_catch_main>
                 ${HEIGHTFACE_SESSION_TEST_SOURCES})
  target_include_directories(heightface_session_tests PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(heightface_session_tests PRIVATE heightface_session hf::catch2
                        heightface_warnings)
  target_compile_definitions(heightface_session_tests PRIVATE
    HEIGHTFACE_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}/tmp")
  catch_discover_tests(heightface_session_tests TEST_PREFIX "session: "
    PROPERTIES TIMEOUT 600 ENVIRONMENT "MESA_SHADER_CACHE_DIR=${CMAKE_BINARY_DIR}/mesa-cache")
endif()

if(HEIGHTFACE_BUILD_BENCHMARKS)
  if(TARGET hf::benchmark)
    file(GLOB HEIGHTFACE_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*.cpp)
    foreach(src ${HEIGHTFACE_BENCH_SOURCES})
      get_filename_component(name ${src} NAME_WE)
      add_executable(bench_${name} ${src})
      target_include_directories(bench_${name} PRIVATE ${PROJECT_SOURCE_DIR})
      target_link_libraries(bench_${name} PRIVATE heightface_model hf::benchmark heightface_warnings)
      if(name STREQUAL "track")  # the optical-flow baseline (cv::calcOpticalFlowPyrLK)
        target_link_libraries(bench_${name} PRIVATE hf::opencv_video)
      endif()
      if(name MATCHES "^(gl|gui)_" AND TARGET heightface_engine)  # GPU benchmarks (headless EGL)
        target_link_libraries(bench_${name} PRIVATE heightface_engine)
      endif()
      if(name MATCHES "^gui_" AND TARGET heightface)  # benchmarks that run the GUI binary
        target_compile_definitions(bench_${name} PRIVATE HEIGHTFACE_GUI_PATH="$<TARGET_FILE:heightface>")
        add_dependencies(bench_${name} heightface)
        # As the GUI does: its allocator policy (app/gui/allocator.h).
        target_sources(bench_${name} PRIVATE ${PROJECT_SOURCE_DIR}/app/gui/allocator.cpp)
      endif()
    endforeach()
  endif()
endif()

