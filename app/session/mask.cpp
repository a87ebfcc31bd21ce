// The mask editor's preview: the model shown with an edited mask.
#include "app/session/session.h"
#include "engine/render/model_interop.h"
#include "model/core/error.h"

namespace hf::gui {

void apply_mask(Session& app, const cv::Mat& mask) {
  // The preview model: the same modes, the edited mask. Texels newly
  // unmasked have no model data (zero) until the model is rebuilt.
  if (!app.model_complete())
    throw Error("the model's modes are still loading; try again in a moment");
  auto edited = std::make_shared<pca::AppearanceModel>(*app.loaded->model);
  edited->mask = mask.clone();
  LoadedModel m = *app.loaded;
  m.face = engine::face_data_from_model(*edited);
  m.model = std::move(edited);
  const auto params = app.params;
  const int frame = app.frame;
  app.upload(std::move(m));
  app.set_params(params);
  app.frame = frame;
}

}  // namespace hf::gui
