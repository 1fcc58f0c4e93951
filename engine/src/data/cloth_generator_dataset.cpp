// Cloth dataset: simulated sequences filtered by edge stretch, split by whole sequences.
#include <BulletSoftBody/btSoftBody.h>

#include <omp.h>

#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>

#include "demea/data/dataset.hpp"
#include "demea/core/error.hpp"
#include "demea/data/generators.hpp"
#include "dataset_generated.hpp"

namespace demea {

namespace {

bool is_test_sequence(int k, double fraction) {
  // Rounded rather than floored, so that even a short run gets its first test sequence early.
  return std::floor((k + 1) * fraction + 0.5) > std::floor(k * fraction + 0.5);
}

std::string sequence_name(int k) {
  char name[32];
  std::snprintf(name, sizeof name, "seq_%05d", k);
  return name;
}

nlohmann::json options_json(const ClothOptions& o) {
  return {{"mode", to_string(o.mode)},
          {"count", o.count},
          {"seed", o.seed},
          {"test_fraction", o.test_fraction},
          {"resolution", o.resolution},
          {"side_m", o.side_m},
          {"seconds", o.seconds},
          {"steps_per_second", o.steps_per_second},
          {"substeps", o.substeps},
          {"frames_per_sequence", o.frames_per_sequence},
          {"max_edge_stretch", o.max_edge_stretch}};
}

// The flat sheet turned and moved onto the training frames as a whole (Kabsch over the summed
// cross-covariance of every training frame with the centred sheet): DEMEA's nodes start from the
// template, and a template whose rows ran the other way started every node near a half turn.
class TemplateAlignment {
 public:
  explicit TemplateAlignment(TriMesh flat) : flat_(std::move(flat)) {}
  void add(const Vertices& frame) {
    const Eigen::RowVector3d centre = frame.colwise().mean();
    covariance_ += flat_.V.transpose() * (frame.rowwise() - centre);
    centres_ += centre;
    ++frames_;
  }
  TriMesh aligned(double& angle_deg) const {
    angle_deg = 0;
    if (frames_ == 0) return flat_;
    Eigen::JacobiSVD<Eigen::Matrix3d> svd(covariance_, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
    D(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0 ? -1.0 : 1.0;
    const Eigen::Matrix3d R = svd.matrixV() * D * svd.matrixU().transpose();
    angle_deg = std::acos(std::clamp((R.trace() - 1.0) / 2.0, -1.0, 1.0)) * 180.0 / M_PI;
    TriMesh mesh = flat_;
    mesh.V = (flat_.V * R.transpose()).rowwise() + centres_ / static_cast<double>(frames_);
    return mesh;
  }

 private:
  TriMesh flat_;  // centred on the origin
  Eigen::Matrix3d covariance_ = Eigen::Matrix3d::Zero();
  Eigen::RowVector3d centres_ = Eigen::RowVector3d::Zero();
  long long frames_ = 0;
};

}  // namespace

ClothReport generate_cloth_dataset(const std::string& out_dir, const ClothOptions& options,
                                   const Progress& progress) {
  if (options.count < 1) throw Error(out_dir, "cloth: --count must be at least 1");
  if (!(options.test_fraction >= 0 && options.test_fraction < 1))
    throw Error(out_dir, "cloth: --test-fraction must be in [0, 1)");
  detail::DatasetFilesGuard guard(out_dir);
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  if (ec) throw Error(out_dir, "cannot create folder: " + ec.message());

  const auto start = std::chrono::steady_clock::now();
  const int n = options.resolution * options.resolution;
  NpyWriter train(out_dir + "/train.npy", n), test(out_dir + "/test.npy", n);
  DatasetMeta meta;
  meta.units = "mm";
  ClothReport report;
  nlohmann::json validation_sequences = nlohmann::json::array();
  std::vector<float> xyz(static_cast<size_t>(n) * 3);
  TemplateAlignment alignment(cloth_template(options.resolution, options.side_m * 1000.0));

  // A run whose sequences keep failing the stretch rule would never finish; stop it early.
  constexpr int kMaxSequencesWithoutFrames = 50;
  // Sequences are independent Bullet worlds: simulate a batch in parallel, consume it in order.
  const int batch = options.threads > 0 ? options.threads : std::max(1, omp_get_num_procs());
  std::vector<ClothSequence> simulated;
  size_t next = 0;
  while (report.train + report.test < options.count) {
    if (report.sequences >= kMaxSequencesWithoutFrames && report.train + report.test == 0)
      throw Error(out_dir, "cloth: no simulated frame passed the edge-stretch rule");
    const int k = report.sequences++;
    if (next == simulated.size()) {
      simulated.assign(static_cast<size_t>(batch), ClothSequence{});
      std::vector<std::exception_ptr> errors(static_cast<size_t>(batch));
#pragma omp parallel for schedule(dynamic, 1) num_threads(batch)
      for (int i = 0; i < batch; ++i) {
        try {
          simulated[static_cast<size_t>(i)] = simulate_cloth_sequence(options, k + i);
        } catch (...) {
          errors[static_cast<size_t>(i)] = std::current_exception();
        }
      }
      for (const auto& error : errors)
        if (error) std::rethrow_exception(error);
      next = 0;
    }
    const ClothSequence sequence = std::move(simulated[next++]);
    std::vector<size_t> kept;
    for (size_t f = 0; f < sequence.frames.size(); ++f)
      if (sequence.max_edge_stretch[f] < options.max_edge_stretch) kept.push_back(f);
    report.simulated_frames += static_cast<long long>(sequence.frames.size());
    report.rejected_frames += static_cast<long long>(sequence.frames.size() - kept.size());
    // Split slots go to sequences that contribute frames, so rejected sequences never shift
    // the share of test sequences.
    const int slot = report.train_sequences + report.test_sequences;
    const bool held_out = is_test_sequence(slot, options.test_fraction);
    bool used = false;
    for (size_t f : kept) {
      if (report.train + report.test >= options.count) break;
      const Vertices& V = sequence.frames[f];
      for (int i = 0; i < n; ++i)
        for (int c = 0; c < 3; ++c) xyz[static_cast<size_t>(3 * i + c)] = static_cast<float>(V(i, c));
      SampleLabel label{"sheet", sequence_name(k), static_cast<int>(f)};
      if (held_out) {
        test.append(xyz.data());
        meta.test_labels.push_back(label);
        ++report.test;
      } else {
        train.append(xyz.data());
        alignment.add(V);
        meta.train_labels.push_back(label);
        ++report.train;
      }
      used = true;
    }
    if (used) {
      ++(held_out ? report.test_sequences : report.train_sequences);
      if (!held_out && report.train_sequences % 10 == 0)
        validation_sequences.push_back(sequence_name(k));
    }
    if (!progress.update(report.train + report.test, options.count,
                         "seq " + std::to_string(k) + " " + sequence.setup))
      throw Cancelled();
  }

  meta.validation = {{"kind", "sequences"}, {"values", validation_sequences}};
  meta.provenance = {
      {"generator", "demea data cloth"},
      {"simulator", "Bullet " + std::to_string(btGetVersion()) + " soft bodies"},
      {"options", options_json(options)},
      {"edge_rule", "every template edge (incl. diagonals): |l - l0| / l0 < max_edge_stretch"},
      {"split", "whole sequences: the k-th sequence with kept frames is test when floor((k+1) f + 1/2) > floor(k f + 1/2)"},
      {"sequences", report.sequences},
      {"simulated_frames", report.simulated_frames},
      {"rejected_frames", report.rejected_frames}};
  double template_turn_deg = 0;
  const TriMesh template_mesh = alignment.aligned(template_turn_deg);
  meta.provenance["template"] = {{"aligned_to", "training frames (Kabsch over all of them)"}, {"turn_deg", template_turn_deg}};
  train.close();
  test.close();
  write_dataset_files(out_dir, template_mesh, meta);
  guard.commit();
  report.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return report;
}

}  // namespace demea
