#include "workers/image_frames.hpp"

#include <algorithm>
#include <filesystem>
#include <map>

#include "views/color_maps.hpp"
#include "demea/core/error.hpp"
#include "demea/reconstruct/image_to_mesh.hpp"
#include "demea/reconstruct/tracking.hpp"
#include "demea/render/image.hpp"
#include "model_session.hpp"

namespace demea::studio {

namespace fs = std::filesystem;

namespace {

std::string canonical(const fs::path& path) {
  std::error_code error;
  const fs::path resolved = fs::weakly_canonical(path, error);
  return (error ? fs::absolute(path) : resolved).lexically_normal().string();
}

// images.json in the folder of `frame` or the one above (frames live in IMGDIR/train or IMGDIR/test).
std::optional<std::string> image_set_dir(const std::string& frame) {
  const fs::path folder = fs::absolute(frame).parent_path();
  for (const fs::path& dir : {folder, folder.parent_path()})
    if (fs::exists(dir / "images.json")) return dir.string();
  return std::nullopt;
}

}  // namespace

std::optional<Vertices> ImageFrames::truthVertices(size_t i) const {
  if (!hasTruth(i)) return std::nullopt;
  const NpyArray& split = truth[i].test ? dataset->test() : dataset->train();
  const Vertices raw = split.sample_vertices(truth[i].sample);
  return spine ? normalise_body(raw, *spine) : raw;
}

QString ImageFrames::truthName(size_t i) const {
  if (!hasTruth(i)) return {};
  return QObject::tr("%1 sample %2").arg(truth[i].test ? QObject::tr("test") : QObject::tr("training")).arg(truth[i].sample);
}

std::vector<std::string> image_sequence_frames(const std::string& dir) {
  if (!fs::is_directory(dir)) throw Error(dir, "not a folder");
  std::vector<std::string> frames;
  for (const auto& entry : fs::directory_iterator(dir)) {
    std::string extension = entry.path().extension().string();
    std::transform(extension.begin(), extension.end(), extension.begin(), [](unsigned char c) { return std::tolower(c); });
    if (entry.is_regular_file() && extension == ".png") frames.push_back(entry.path().string());
  }
  if (frames.empty()) throw Error(dir, "holds no PNG frames (*.png)");
  std::sort(frames.begin(), frames.end());
  return frames;
}

std::string modality_description(render::Modality modality) {
  return modality == render::Modality::Depth ? "depth images (16-bit greyscale PNGs in millimetres)"
                                             : "RGB images (8-bit PNGs)";
}

void check_frame(const std::string& path, render::Modality modality) {
  try {
    if (modality == render::Modality::Depth) render::read_depth_png(path);
    else render::read_rgb_png(path);
  } catch (const std::exception& e) {
    throw Error(std::string(e.what()) + "; the open model takes " + modality_description(modality));
  }
}

void find_ground_truth(ImageFrames& frames, int64_t vertices, render::DepthNormalisation normalisation) {
  frames.truth.assign(frames.paths.size(), FrameTruth{});
  frames.dataset.reset();
  frames.spine.reset();
  frames.truth_note.clear();
  if (frames.paths.empty()) return;
  const std::optional<std::string> set_dir = image_set_dir(frames.paths.front());
  if (!set_dir) {
    frames.truth_note = QObject::tr("no images.json beside the images: the ground truth is unknown");
    return;
  }
  try {
    const render::ImageSet set = render::ImageSet::open(*set_dir);
    const std::string data_dir = set.description["dataset"].value("dir", std::string());
    auto dataset = std::make_shared<const Dataset>(Dataset::open(data_dir));
    if (dataset->test().vertices() != vertices)
      throw Error(data_dir, "its meshes have " + std::to_string(dataset->test().vertices()) + " vertices, the model's " +
                                std::to_string(vertices));
    if (normalisation == render::DepthNormalisation::BodyCrop) frames.spine = spine_landmarks(*dataset);
    std::map<std::string, FrameTruth> shown;
    for (const auto& entry : set.train) shown[canonical(entry.path)] = {false, entry.sample};
    for (const auto& entry : set.test) shown[canonical(entry.path)] = {true, entry.sample};
    size_t found = 0;
    for (size_t i = 0; i < frames.paths.size(); ++i) {
      const auto it = shown.find(canonical(frames.paths[i]));
      const NpyArray* split = it == shown.end() ? nullptr : it->second.test ? &dataset->test() : &dataset->train();
      if (split && it->second.sample >= 0 && it->second.sample < split->samples()) {
        frames.truth[i] = it->second;
        ++found;
      }
    }
    if (found < frames.paths.size())
      frames.truth_note = QObject::tr("%1 of %2 frames are not in the image set %3")
                              .arg(frames.paths.size() - found).arg(frames.paths.size()).arg(QString::fromStdString(*set_dir));
    if (found > 0) frames.dataset = std::move(dataset);
  } catch (const std::exception& e) {
    frames.truth_note = QObject::tr("no ground truth: %1").arg(QString::fromStdString(e.what()));
  }
}

QImage frame_preview(const std::string& path, render::Modality modality) {
  if (modality == render::Modality::Rgb) {
    const render::RgbImage rgb = render::read_rgb_png(path);
    QImage image(rgb.width, rgb.height, QImage::Format_RGB888);
    for (int y = 0; y < rgb.height; ++y)
      std::copy_n(rgb.rgb.data() + static_cast<size_t>(y) * rgb.width * 3, static_cast<size_t>(rgb.width) * 3, image.scanLine(y));
    return image;
  }
  const render::DepthImage depth = render::read_depth_png(path);
  float nearest = 0, farthest = 0;
  for (float d : depth.metres)
    if (d > 0) nearest = nearest > 0 ? std::min(nearest, d) : d, farthest = std::max(farthest, d);
  QImage image(depth.width, depth.height, QImage::Format_RGB32);
  const QRgb background = qRgb(64, 64, 64);
  for (int y = 0; y < depth.height; ++y) {
    auto* line = reinterpret_cast<QRgb*>(image.scanLine(y));
    for (int x = 0; x < depth.width; ++x) {
      const float d = depth.metres[static_cast<size_t>(y) * depth.width + x];
      line[x] = d > 0 ? color_map_sample(ColorMap::Magma, 0.2 + 0.8 * (farthest > nearest ? 1.0 - (d - nearest) / (farthest - nearest) : 1.0)).rgb() : background;
    }
  }
  return image;
}

bool ImageEncodeJob::start(std::shared_ptr<const ModelSession> session, std::vector<std::string> frames) {
  if (!session || !session->imageModel()) return false;
  return startWork<std::shared_ptr<const ImageFrames>>(
      [session, frames = std::move(frames)](TaskProgress& progress) {
        auto result = std::make_shared<ImageFrames>();
        result->session = session;
        result->paths = frames;
        const ImageModel& model = *session->imageModel();
        try {
          result->latents = encode_frames(model, frames, progress.progressFor(0));
        } catch (const Error& e) {
          throw Error(std::string(e.what()) + "; the open model takes " + modality_description(model.modality()));
        }
        find_ground_truth(*result, session->meshTemplate().mesh.num_vertices(), model.depth_normalisation());
        return std::shared_ptr<const ImageFrames>(std::move(result));
      },
      [this](std::shared_ptr<const ImageFrames> result) { emit finished(result); });
}

}  // namespace demea::studio
