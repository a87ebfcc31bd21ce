# app: the two programs, and the GUI's session. They only wire model and
# engine together.
file(GLOB HEIGHTFACE_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
add_executable(heightface-cli ${HEIGHTFACE_CLI_SOURCES})
heightface_include_root(heightface-cli app/cli)
target_link_libraries(heightface-cli PRIVATE heightface_model heightface_warnings)
heightface_pch(heightface-cli)

# The GUI's state and work (app/session/): the loaded model, playback, the
# editors and their undo, jobs, export, recovery. No ImGui: it is not linked
# here, and no session file may include it; the GUI's panels draw the
# session, the tests (tests/session/) call it.
file(GLOB HEIGHTFACE_SESSION_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/session/*.cpp)
file(GLOB HEIGHTFACE_GUI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/gui/*.cpp)
if(HEIGHTFACE_BUILD_GUI AND TARGET heightface_engine AND HEIGHTFACE_GUI_SOURCES)
  add_library(heightface_session STATIC ${HEIGHTFACE_SESSION_SOURCES})
  heightface_include_root(heightface_session app/session)
  target_link_libraries(heightface_session PUBLIC heightface_model heightface_engine
                        PRIVATE heightface_warnings)
  heightface_pch(heightface_session)
  heightface_forbid_includes(app/session "imgui|backends/|GLFW/|app/gui/|app/cli/"
                             "the session is the GUI's state without ImGui nor the window (docs/design.md)")

  add_executable(heightface ${HEIGHTFACE_GUI_SOURCES})
  heightface_include_root(heightface app/gui)
  target_link_libraries(heightface PRIVATE heightface_session hf::imgui hf::glfw heightface_warnings)
  heightface_pch(heightface)
endif()
