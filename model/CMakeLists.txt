# model: the science. No GL, no window: Eigen, OpenCV, OpenMesh, Embree, TBB.
# Every stage lives in its own sub-folder; sources are picked up by glob so a
# new stage only adds files.
file(GLOB_RECURSE HEIGHTFACE_MODEL_SOURCES CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(heightface_model STATIC ${HEIGHTFACE_MODEL_SOURCES})
target_include_directories(heightface_model PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(heightface_model SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS} /usr/include/stb)
target_link_libraries(heightface_model
  PUBLIC Eigen3::Eigen ${OpenCV_LIBS} nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE heightface_warnings OpenMeshCore TinyGLTF::TinyGLTF embree TBB::tbb)
target_compile_definitions(heightface_model PUBLIC
  HEIGHTFACE_ASSETS_DIR="${PROJECT_SOURCE_DIR}/assets")
target_compile_options(heightface_model PRIVATE $<$<CONFIG:Sanitize>:${HEIGHTFACE_SANITIZE_MODEL_OPT}>)
# The readers of files a user hands in (tests/fuzz/ fuzzes each): with
# HEIGHTFACE_BUILD_FUZZERS they carry libFuzzer's coverage instrumentation, the
# rest of the library does not (it would only slow the build).
set(HEIGHTFACE_READER_SOURCES scan/mesh_io.cpp scan/landmarks.cpp scan/scan_folder.cpp scan/ground_truth.cpp
    track/tracks.cpp pca/model_io.cpp gltf/gltf_reader.cpp gltf/glb_meshopt.cpp gltf/param_track.cpp
    ingest/cameras.cpp anim/keys.cpp)
if(HEIGHTFACE_BUILD_FUZZERS)
  list(TRANSFORM HEIGHTFACE_READER_SOURCES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/)
  set_source_files_properties(${HEIGHTFACE_READER_SOURCES} TARGET_DIRECTORY heightface_model
                              PROPERTIES COMPILE_OPTIONS -fsanitize=fuzzer-no-link)
endif()
# Optional: EXT_meshopt_compression in the glTF export (Debian: libmeshoptimizer-dev).
find_package(meshoptimizer CONFIG QUIET)
if(meshoptimizer_FOUND)
  target_link_libraries(heightface_model PRIVATE meshoptimizer::meshoptimizer)
  target_compile_definitions(heightface_model PRIVATE HEIGHTFACE_HAVE_MESHOPT=1)
endif()
