#pragma once
// The GUI's panels: each draws the session (app/session/session.h) with
// ImGui and calls it; none holds state of its own but ImGui's. One file each.
#include "app/session/session.h"

namespace hf::gui {

void panel_menu(Session& app);      // panel_menu.cpp: the main menu bar
void panel_model(Session& app);     // panel_model.cpp: open, build progress, info
void panel_modes(Session& app);     // panel_modes.cpp: sliders, reset, random; the Controls tab
void panel_playback(Session& app);  // panel_playback.cpp
void panel_timeline(
    Session& app);  // panel_timeline.cpp: keys, curves, transport, recording, presets
void panel_display(Session& app);     // panel_display.cpp: LOD, shading, overlays
void panel_images(Session& app);      // panel_images.cpp: texture/height/mask views, mask editor
void panel_plots(Session& app);       // panel_plots.cpp
void panel_landmarks(Session& app);   // panel_landmarks.cpp: the landmark editor
void panel_errors(Session& app);      // panel_errors.cpp: the error modal
void panel_export(Session& app);      // panel_export.cpp: the export dialog
void panel_recovery(Session& app);    // panel_recovery.cpp: "Recover unsaved edits?"
void viewport_input(Session& app);    // viewport.cpp: orbit/pan/zoom
void viewport_overlay(Session& app);  // viewport.cpp: labels over the 3D view

}  // namespace hf::gui
