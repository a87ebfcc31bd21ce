// Views of the mean-shape image space (the synthesized texture, its height
// map, the mask) and the mask editor: paint (left button) or erase (right
// button) the mask, then preview the substituted mouth and eyes (paper
// Figure 2) on the live face.
#include <imgui.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "app/gui/layout.h"
#include "app/gui/panels.h"
#include "engine/render/model_interop.h"
#include "model/core/atomic_file.h"
#include "model/core/error.h"

namespace hf::gui {

void panel_images(Session& app) {
  place(false, 0.0f, 0.58f);
  ImGui::Begin("Mean-shape images");
  if (!app.renderer || !app.image_view) {
    ImGui::TextDisabled("no model");
    ImGui::End();
    return;
  }
  int kind = static_cast<int>(app.image_panel);
  ImGui::RadioButton("Texture", &kind, 0);
  ImGui::SameLine();
  ImGui::RadioButton("Height", &kind, 1);
  ImGui::SameLine();
  ImGui::RadioButton("Mask", &kind, 2);
  app.image_panel = static_cast<ImagePanel>(kind);
  app.renderer->update();
  // Redrawn only when the synthesis or what is shown changed (not every frame).
  auto& shown = app.image_view_shown;
  if (shown.generation != app.renderer->synthesis_generation() || shown.kind != kind ||
      shown.range != app.draw.height_range_mm) {
    app.image_view->render(app.renderer->synthesized(), app.renderer->mask_texture(),
                           static_cast<engine::ImageKind>(kind), app.draw.height_range_mm);
    shown = {app.renderer->synthesis_generation(), kind, app.draw.height_range_mm};
  }
  const float side = ImGui::GetContentRegionAvail().x;
  const ImVec2 origin = ImGui::GetCursorScreenPos();
  ImGui::Image(reinterpret_cast<ImTextureID>(static_cast<intptr_t>(app.image_view->texture().id())),
               ImVec2(side, side));
  const int R = app.renderer->image_size();
  if (app.image_panel == ImagePanel::Height) {
    ImGui::SetNextItemWidth(-110);
    ImGui::SliderFloat("colour range", &app.draw.height_range_mm, 0.2f, 15.0f, "+-%.1f mm");
  }
  if (app.image_panel == ImagePanel::Mask) {
    cv::Mat& edit = app.mask.edit;
    if (edit.empty() || edit.rows != R) {
      edit = app.loaded->face.mask.empty() ? cv::Mat::zeros(R, R, CV_8UC1)
                                           : app.loaded->face.mask.clone();
    }
    ImGui::SetNextItemWidth(-110);
    ImGui::SliderFloat("brush", &app.mask.brush_px, 1.0f, 40.0f, "%.0f texels");
    if (ImGui::IsItemHovered() || ImGui::IsWindowHovered()) {
      const ImVec2 mouse = ImGui::GetIO().MousePos;
      const float u = (mouse.x - origin.x) / side, v = (mouse.y - origin.y) / side;
      if (u >= 0 && u < 1 && v >= 0 && v < 1) {
        ImGui::GetWindowDrawList()->AddCircle(mouse, app.mask.brush_px * side / R,
                                              IM_COL32(255, 255, 0, 200));
        const bool paint = ImGui::IsMouseDown(ImGuiMouseButton_Left);
        const bool erase = ImGui::IsMouseDown(ImGuiMouseButton_Right);
        if (paint || erase) {
          cv::circle(edit, cv::Point(static_cast<int>(u * R), static_cast<int>(v * R)),
                     static_cast<int>(app.mask.brush_px), cv::Scalar(paint ? 255 : 0), cv::FILLED);
          app.mask.dirty = true;
          app.touch();
        }
      }
    }
    const int painted = cv::countNonZero(edit);
    ImGui::Text("%d masked texels%s", painted, app.mask.dirty ? " (edited)" : "");
    ImGui::BeginDisabled(!app.mask.dirty || !app.model_complete());  // needs every mode
    if (ImGui::Button("Preview substitutes")) {
      try {
        apply_mask(app, edit);
        app.mask.dirty = false;
      } catch (const std::exception& e) {
        app.report(std::string("cannot apply the mask: ") + e.what());
      }
    }
    ImGui::EndDisabled();
    ImGui::SameLine();
    if (ImGui::Button("Save mask")) {
      try {
        const auto path = app.loaded->model_dir / "mask_edited.png";
        write_image_atomic(path, edit);
        app.report("saved the edited mask to " + path.string() +
                   "; rebuild the model with it to model the unmasked texels");
      } catch (const std::exception& e) {
        app.report(e.what());
      }
    }
    ImGui::SameLine();
    if (ImGui::Button("Revert")) {
      edit = app.loaded->face.mask.empty() ? cv::Mat::zeros(R, R, CV_8UC1)
                                           : app.loaded->face.mask.clone();
      app.mask.dirty = false;
    }
    ImGui::TextDisabled("left: paint, right: erase");
  }
  ImGui::End();
}

}  // namespace hf::gui
