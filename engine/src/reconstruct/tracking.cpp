#include "demea/reconstruct/tracking.hpp"

#include <algorithm>
#include <map>
#include <optional>

#include "demea/data/dataset.hpp"
#include "demea/core/error.hpp"
#include "demea/geometry/metrics.hpp"
#include "demea/reconstruct/body_normalisation.hpp"

namespace demea {

std::vector<Latent> encode_frames(const ImageModel& model, const std::vector<std::string>& frames,
                                  const Progress& progress) {
  constexpr size_t kBatch = 16;
  std::vector<Latent> latents;
  latents.reserve(frames.size());
  for (size_t start = 0; start < frames.size(); start += kBatch) {
    const std::vector<std::string> batch(frames.begin() + static_cast<long>(start),
                                         frames.begin() + static_cast<long>(std::min(frames.size(), start + kBatch)));
    for (auto& z : model.encode_images(batch)) latents.push_back(std::move(z));
    if (!progress.update(static_cast<long long>(latents.size()), static_cast<long long>(frames.size()), "encoding"))
      throw Cancelled();
  }
  return latents;
}

namespace {

double mean_distance(const Vertices& a, const Vertices& b) { return per_vertex_error(a, b).mean(); }

// The test samples of each (identity, sequence), ordered by frame; sequences of one frame dropped.
std::vector<std::vector<int64_t>> test_sequences(const Dataset& data) {
  std::map<std::pair<std::string, std::string>, std::vector<std::pair<int, int64_t>>> grouped;
  const auto& labels = data.meta().test_labels;
  for (size_t i = 0; i < labels.size(); ++i)
    grouped[{labels[i].identity, labels[i].sequence}].push_back({labels[i].frame, static_cast<int64_t>(i)});
  std::vector<std::vector<int64_t>> sequences;
  for (auto& [key, frames] : grouped) {
    if (frames.size() < 2) continue;
    std::sort(frames.begin(), frames.end());
    std::vector<int64_t> samples;
    for (const auto& frame : frames) samples.push_back(frame.second);
    sequences.push_back(std::move(samples));
  }
  return sequences;
}

}  // namespace

TrackingEvaluation evaluate_tracking(const ImageModel& model, const std::string& image_dir,
                                     const std::vector<double>& alphas, const Progress& progress) {
  const render::ImageSet images = render::ImageSet::open(image_dir);
  if (images.modality != model.modality())
    throw Error(image_dir, std::string("holds ") + render::modality_name(images.modality) + " images, the bundle reads " +
                               render::modality_name(model.modality()));
  const Dataset data = Dataset::open(images.description.at("dataset").at("dir").get<std::string>());
  if (data.template_mesh().num_vertices() != model.mesh_template().mesh.num_vertices())
    throw Error(image_dir, "shows a dataset whose meshes have another vertex count than the bundle's");
  std::optional<SpineLandmarks> spine;
  if (model.depth_normalisation() == render::DepthNormalisation::BodyCrop) spine = spine_landmarks(data);
  std::map<int64_t, std::string> image_of_sample;
  for (const auto& entry : images.test)
    if (entry.view == 0) image_of_sample[entry.sample] = entry.path;

  TrackingEvaluation evaluation;
  evaluation.units = data.meta().units;
  std::vector<std::vector<int64_t>> sequences;
  std::vector<std::string> frames;
  for (auto& sequence : test_sequences(data)) {
    std::vector<int64_t> rendered;
    for (int64_t sample : sequence)
      if (image_of_sample.count(sample)) rendered.push_back(sample);
    if (rendered.size() < 2) continue;
    for (int64_t sample : rendered) frames.push_back(image_of_sample[sample]);
    sequences.push_back(std::move(rendered));
  }
  if (sequences.empty())
    throw Error(data.dir(), "has no test sequence of two or more rendered frames (labels: identity, sequence, frame)");
  evaluation.sequences = static_cast<int>(sequences.size());
  evaluation.frames = static_cast<long long>(frames.size());

  // The ground truth and its motion do not depend on alpha: once, in the frames' order.
  std::vector<Vertices> truths;
  truths.reserve(frames.size());
  double true_motion = 0;
  long long pairs = 0;
  for (const auto& sequence : sequences)
    for (size_t t = 0; t < sequence.size(); ++t) {
      const Vertices raw = data.test().sample_vertices(sequence[t]);
      truths.push_back(spine ? normalise_body(raw, *spine) : raw);
      if (t > 0) {
        true_motion += mean_distance(truths.back(), truths[truths.size() - 2]);
        ++pairs;
      }
    }
  true_motion /= static_cast<double>(pairs);

  const std::vector<Latent> latents = encode_frames(model, frames, progress);
  for (double alpha : alphas) {
    TrackingFigures row;
    row.alpha = alpha;
    row.true_motion = true_motion;
    size_t next = 0;
    for (const auto& sequence : sequences) {
      const std::vector<Latent> own(latents.begin() + static_cast<long>(next),
                                    latents.begin() + static_cast<long>(next + sequence.size()));
      Vertices previous;
      const auto smoothed = smooth_latents(own, alpha);
      for (size_t t = 0; t < sequence.size(); ++t) {
        const Vertices predicted = model.decode(smoothed[t]);
        row.error += mean_distance(predicted, truths[next + t]);
        if (t > 0) row.predicted_motion += mean_distance(predicted, previous);
        previous = predicted;
      }
      next += sequence.size();
    }
    row.error /= static_cast<double>(evaluation.frames);
    row.predicted_motion /= static_cast<double>(pairs);
    evaluation.rows.push_back(row);
  }
  return evaluation;
}

}  // namespace demea
