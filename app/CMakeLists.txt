# app: the two programs. They only wire model and engine together.
file(GLOB HEIGHTFACE_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
add_executable(heightface-cli ${HEIGHTFACE_CLI_SOURCES})
heightface_include_root(heightface-cli app/cli)
target_link_libraries(heightface-cli PRIVATE heightface_model heightface_warnings)
heightface_pch(heightface-cli)

file(GLOB HEIGHTFACE_GUI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/gui/*.cpp)
if(HEIGHTFACE_BUILD_GUI AND TARGET heightface_engine AND HEIGHTFACE_GUI_SOURCES)
  add_executable(heightface ${HEIGHTFACE_GUI_SOURCES})
  heightface_include_root(heightface app/gui)
  target_link_libraries(heightface PRIVATE heightface_model heightface_engine hf::imgui hf::glfw heightface_warnings)
  heightface_pch(heightface)
endif()
