# engine: the GPU. GL context (GLFW window or headless EGL), RAII GL objects,
# shaders, GPU warping/baking, the LOD face renderer. Links model, never the
# other way round.
file(GLOB_RECURSE HEIGHTFACE_ENGINE_SOURCES CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(NOT HEIGHTFACE_ENGINE_SOURCES)
  return()
endif()
# shaders/*.glsl are embedded into the library so the programs are relocatable.
file(GLOB HEIGHTFACE_SHADER_FILES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/shaders/*.glsl)
set(HEIGHTFACE_EMBEDDED_SHADERS ${CMAKE_CURRENT_BINARY_DIR}/embedded_shaders.cpp)
add_custom_command(OUTPUT ${HEIGHTFACE_EMBEDDED_SHADERS}
  COMMAND ${CMAKE_COMMAND} -DSHADER_DIR=${PROJECT_SOURCE_DIR}/shaders
          -DOUT=${HEIGHTFACE_EMBEDDED_SHADERS} -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_shaders.cmake
  DEPENDS ${HEIGHTFACE_SHADER_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/embed_shaders.cmake
  COMMENT "Embedding shaders/*.glsl" VERBATIM)
add_library(heightface_engine STATIC ${HEIGHTFACE_ENGINE_SOURCES} ${HEIGHTFACE_EMBEDDED_SHADERS})
heightface_include_root(heightface_engine engine)
target_compile_definitions(heightface_engine PUBLIC GL_GLEXT_PROTOTYPES)
# From the model, the engine takes plain data and the CPU references its GPU
# paths must agree with: core (Mesh, Cylinder, errors), geom (EncodedFrame,
# masks), pca (AppearanceModel, the masked fill), ingest (the atlas
# reprojection). Never the scan stage (it never reads a scan file): that stage
# is not linked here, and no engine file may include its headers.
target_link_libraries(heightface_engine
  PUBLIC model_core model_geom model_ingest model_pca hf::gl hf::glm hf::glfw
  PRIVATE heightface_warnings)
heightface_forbid_includes(engine "model/scan/|app/|imgui"
                           "the engine never reads scan files nor knows the app (docs/design.md)")
