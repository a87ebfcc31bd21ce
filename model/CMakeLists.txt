# model: the science. No GL, no window. One static library per stage
# (model/<stage>/ is the target model_<stage>, sources picked up by glob), each
# linking only the stages and packages it uses: PUBLIC what its headers expose,
# PRIVATE what only its sources use. A stage sees the headers of the stages it
# links and no others (heightface_include_root, top-level CMakeLists.txt), so an
# include of a stage it does not depend on is a compile error, and a call into
# one a link error (every program links exactly the closure of what it asks
# for). The graph has no cycle; a new stage is one heightface_stage() line.
#
# heightface_stage(<stage> [DEPS <stage|hf::pkg>...] [PRIVATE_DEPS <stage|hf::pkg>...])
#   A bare name is a model stage (scan -> model_scan), hf::<pkg> a package
#   (third_party/CMakeLists.txt).
function(heightface_stage stage)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "" "DEPS;PRIVATE_DEPS")
  set(target model_${stage})
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${stage}/*.cpp)
  if(NOT sources)
    message(FATAL_ERROR "model/${stage}: no .cpp files for heightface_stage(${stage})")
  endif()
  add_library(${target} STATIC ${sources})
  heightface_include_root(${target} model/${stage})
  foreach(scope DEPS PRIVATE_DEPS)
    set(libs)
    foreach(dep IN LISTS arg_${scope})
      if(dep MATCHES "::")
        list(APPEND libs ${dep})
      else()
        list(APPEND libs model_${dep})
      endif()
    endforeach()
    set(arg_${scope} ${libs})
  endforeach()
  target_link_libraries(${target} PUBLIC ${arg_DEPS} PRIVATE ${arg_PRIVATE_DEPS} heightface_warnings)
  # One precompiled header for every stage: each links core, so each has
  # core's flags and definitions, and 9 copies (170 MB each) would only fill
  # the disk.
  if(stage STREQUAL "core")
    heightface_pch(${target})
  elseif(HEIGHTFACE_PCH)
    target_precompile_headers(${target} REUSE_FROM model_core)
  endif()
  # Build type Sanitize (.ci/sanitize.sh): the numeric stages at -O1 so the
  # instrumented suite runs in minutes.
  target_compile_options(${target} PRIVATE $<$<CONFIG:Sanitize>:${HEIGHTFACE_SANITIZE_MODEL_OPT}>)
  set_property(GLOBAL APPEND PROPERTY HEIGHTFACE_MODEL_STAGES ${target})
endfunction()

# Dependency order. core holds what every stage shares: errors, progress,
# atomic file writes, and the plain data types Mesh and Cylinder.
heightface_stage(core DEPS hf::eigen hf::opencv hf::threads hf::json)
# Reading and writing scan folders: meshes, textures, landmarks, sequence.json,
# ground truth.
heightface_stage(scan DEPS core hf::json)
# Coarse mesh, height images, LOD grid, masks, encoding a folder.
heightface_stage(geom DEPS core scan PRIVATE_DEPS hf::json hf::embree hf::tbb)
# Atlas and camera-rig folders to cylindrical frames.
heightface_stage(ingest DEPS core scan PRIVATE_DEPS hf::json hf::tbb)
# The synthetic scanner (generated scan folders with ground truth).
heightface_stage(synth DEPS core PRIVATE_DEPS scan gltf hf::json hf::tinygltf hf::tbb)
target_compile_definitions(model_synth PRIVATE HEIGHTFACE_ASSETS_DIR="${PROJECT_SOURCE_DIR}/assets")
# Landmark tracking through a sequence, the tracks file.
heightface_stage(track DEPS core scan PRIVATE_DEPS geom ingest hf::json hf::opencv_video hf::tbb)
# The appearance model: PCA, masked fill, evaluation, the model folder.
heightface_stage(pca DEPS core scan geom hf::json PRIVATE_DEPS hf::tbb)
# glTF: writing the morph-target face, reading glTF, meshopt compression.
heightface_stage(gltf DEPS core geom pca hf::json
                 PRIVATE_DEPS hf::tinygltf hf::meshoptimizer hf::tbb)
# Keyframe animation: the keys file, curves, edits, recording; sampled to a ParamTrack.
heightface_stage(anim DEPS core gltf pca PRIVATE_DEPS synth hf::json)
# What leaves Heightface: a model as glTF or per-frame meshes (the one export
# path of the CLI and the app), landmarks as files.
heightface_stage(export DEPS core gltf pca track PRIVATE_DEPS anim geom scan)
# The whole build: scan folder to model folder, and its cache.
heightface_stage(pipeline DEPS core geom pca track PRIVATE_DEPS ingest scan synth hf::json)

# Every folder of model/ is a stage: one left out would be silently unbuilt.
get_property(stages GLOBAL PROPERTY HEIGHTFACE_MODEL_STAGES)
file(GLOB folders LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(folder IN LISTS folders)
  if(IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${folder} AND NOT model_${folder} IN_LIST stages)
    message(FATAL_ERROR "model/${folder} is not built: add heightface_stage(${folder} DEPS ...) "
                        "to model/CMakeLists.txt")
  endif()
endforeach()

heightface_forbid_includes(model "GL/|GLES|EGL/|GLFW/|glm/|imgui|backends/|engine/|app/"
                           "model/ never touches GL nor knows the engine or the app (docs/design.md)")

# The whole library, for the programs and the tests.
add_library(heightface_model INTERFACE)
target_link_libraries(heightface_model INTERFACE ${stages})

# The readers of files a user hands in (tests/fuzz/ fuzzes each): with
# HEIGHTFACE_BUILD_FUZZERS they carry libFuzzer's coverage instrumentation, the
# rest of the library does not (it would only slow the build).
set(HEIGHTFACE_READER_SOURCES scan/mesh_io.cpp scan/landmarks.cpp scan/scan_folder.cpp scan/ground_truth.cpp
    track/tracks.cpp pca/model_io.cpp gltf/gltf_reader.cpp gltf/glb_meshopt.cpp gltf/param_track.cpp
    ingest/cameras.cpp anim/keys.cpp)
if(HEIGHTFACE_BUILD_FUZZERS)
  list(TRANSFORM HEIGHTFACE_READER_SOURCES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/)
  # Without the stage's precompiled header: clang refuses one built without
  # the instrumentation.
  set_source_files_properties(${HEIGHTFACE_READER_SOURCES} PROPERTIES
    COMPILE_OPTIONS -fsanitize=fuzzer-no-link SKIP_PRECOMPILE_HEADERS ON)
endif()
