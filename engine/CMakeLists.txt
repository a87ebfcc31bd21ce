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
target_compile_definitions(heightface_engine PUBLIC GL_GLEXT_PROTOTYPES)
target_link_libraries(heightface_engine
  PUBLIC heightface_model OpenGL::OpenGL OpenGL::EGL glm::glm glfw
  PRIVATE heightface_warnings)
