#include "model_session.hpp"

#include "demea/nn/training.hpp"

namespace demea::studio {

std::shared_ptr<ModelSession> ModelSession::open(const std::string& path) {
  auto session = std::make_shared<ModelSession>();
  session->model_ = Model::load(path);
  if (session->model_->info().image_encoder.is_object()) session->image_model_ = ImageModel::load(path);
  session->path_ = path;
  session->front_ = detect_front_direction(session->meshTemplate().mesh.V, session->info().up);
  return session;
}

nlohmann::json ModelSession::evaluateTestSplit(const std::string& data_dir, const Progress& progress) const {
  return evaluate_model(path_, data_dir, progress);
}

QString ModelSession::displayName() const {
  QString name = QString::fromStdString(info().model);
  if (!info().variant.empty()) name += "/" + QString::fromStdString(info().variant);
  return name + QString(" z=%1").arg(latentSize());
}

}  // namespace demea::studio
