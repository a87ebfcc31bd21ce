# engine: the GPU. GL context (GLFW window or headless EGL), RAII GL objects,
# shaders, GPU warping/baking, the LOD face renderer. Links model, never the
# other way round.
file(GLOB_RECURSE HEIGHTFACE_ENGINE_SOURCES CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(NOT HEIGHTFACE_ENGINE_SOURCES)
  return()
endif()
add_library(heightface_engine STATIC ${HEIGHTFACE_ENGINE_SOURCES})
target_compile_definitions(heightface_engine PUBLIC GL_GLEXT_PROTOTYPES
  HEIGHTFACE_SHADERS_DIR="${PROJECT_SOURCE_DIR}/shaders")
target_link_libraries(heightface_engine
  PUBLIC heightface_model OpenGL::OpenGL OpenGL::EGL glm::glm glfw
  PRIVATE heightface_warnings)
