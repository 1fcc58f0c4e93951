#pragma once
// Depth and RGB sequences through an image-to-mesh bundle: encoding frames in batches with
// progress, and measuring what the causal smoothing of supplement S.1 does on a rendered test
// sequence (per-frame jitter and error against the ground truth).
#include <string>
#include <vector>

#include "demea/core/latent_ops.hpp"
#include "demea/core/progress.hpp"
#include "demea/reconstruct/image_to_mesh.hpp"

namespace demea {

// The latent code of each frame (PNG of the bundle's modality), encoded in batches of 16;
// progress counts frames ("encoding"). Throws demea::Error naming an unreadable frame, and
// Cancelled when progress asks to stop.
std::vector<Latent> encode_frames(const ImageModel& model, const std::vector<std::string>& frames,
                                  const Progress& progress = {});

// Figures for one smoothing factor, over every frame of every test sequence, in the data's units.
struct TrackingFigures {
  double alpha = 1;
  double error = 0;             // mean per-vertex distance to the ground truth
  double predicted_motion = 0;  // mean per-vertex displacement between consecutive frames
  double true_motion = 0;       // the same for the ground truth
  double jitter() const { return predicted_motion - true_motion; }
};

struct TrackingEvaluation {
  int sequences = 0;
  long long frames = 0;
  std::string units;
  std::vector<TrackingFigures> rows;  // one per alpha, in the order asked
};

// Reconstructs the test images (view 0) of the image set `image_dir`, groups them into the
// dataset's test sequences (labels: identity and sequence, ordered by frame), smooths the latents
// of each sequence causally with every alpha in `alphas`, and compares the decoded meshes with the
// dataset's (for a BodyCrop bundle, with S.6's normalised bodies). Throws demea::Error naming the file for an image set whose modality, size or dataset
// does not fit the bundle, or a dataset without sequences of at least two frames.
TrackingEvaluation evaluate_tracking(const ImageModel& model, const std::string& image_dir,
                                     const std::vector<double>& alphas, const Progress& progress = {});

}  // namespace demea
