#pragma once
// Depth or RGB frames that an image-to-mesh bundle reconstructs (docs/reconstruction.md): the PNGs
// of a folder, a frame's ground truth from the image set it belongs to (images.json), a preview of
// a frame for the input panel, and ImageEncodeJob, which encodes frames on a background thread
// (a PolledJob, like LatentMapJob). No widget. Needs the model library.
#include <QImage>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "demea/data/dataset.hpp"
#include "demea/core/latent_ops.hpp"
#include "demea/reconstruct/body_normalisation.hpp"
#include "demea/render/dataset_images.hpp"
#include "workers/polled_job.hpp"

namespace demea::studio {

class ModelSession;

// The dataset sample an image set says a frame shows; sample -1 when the frame is not in the set.
struct FrameTruth {
  bool test = false;
  int64_t sample = -1;
};

struct ImageFrames {
  std::shared_ptr<const ModelSession> session;  // the model that encoded them
  std::vector<std::string> paths;
  std::vector<Latent> latents;             // one per frame, as encoded (not smoothed)
  std::shared_ptr<const Dataset> dataset;  // the dataset of the frames' image set; null when none
  std::vector<FrameTruth> truth;           // one per frame
  std::optional<SpineLandmarks> spine;     // a body-crop model learnt S.6's normalised bodies
  QString truth_note;                      // why a frame has no ground truth; empty when all have one

  // The ground-truth vertices of frame `i` (normalised as the model learnt them) and their name
  // ("test sample 3"); nullopt without one.
  std::optional<Vertices> truthVertices(size_t i) const;
  QString truthName(size_t i) const;
  bool hasTruth(size_t i) const { return dataset && i < truth.size() && truth[i].sample >= 0; }
};

// The PNG files in `dir`, sorted by name. Throws demea::Error(dir, ...) when there is none.
std::vector<std::string> image_sequence_frames(const std::string& dir);

// What the model takes, for messages: "depth images (16-bit greyscale PNGs in millimetres)".
std::string modality_description(render::Modality modality);

// Reads `path` as the model's modality; throws demea::Error naming the file, what is wrong and what
// the model takes (an RGB PNG for a depth model, not a PNG, ...).
void check_frame(const std::string& path, render::Modality modality);

// Finds the image set of the frames (images.json in a frame's folder or the one above it) and the
// dataset it names, and the sample each frame shows; fills dataset, truth and truth_note. Never
// throws: a missing or unreadable set or dataset becomes the note. `vertices` and `normalisation`:
// the model's (BodyCrop: the truth is normalised to the template's spine, as in demea eval-track).
void find_ground_truth(ImageFrames& frames, int64_t vertices, render::DepthNormalisation normalisation);

// A frame as the user sees it: depth false-coloured over its measured range (near bright, far
// dark; pixels without depth (0) dark grey), RGB as it is. Throws demea::Error naming the file.
QImage frame_preview(const std::string& path, render::Modality modality);

class ImageEncodeJob : public PolledJob {
  Q_OBJECT
 public:
  explicit ImageEncodeJob(QObject* parent = nullptr) : PolledJob(parent) {}

  // Starts encoding `frames` with the session's image model and looking up their ground truth;
  // refuses (false) while a job runs or without an image model. Progress, Cancel, failed() and
  // cancelled(): PolledJob.
  bool start(std::shared_ptr<const ModelSession> session, std::vector<std::string> frames);

 signals:
  void finished(std::shared_ptr<const demea::studio::ImageFrames> frames);
};

}  // namespace demea::studio
