#pragma once
// Synthetic dataset generators. Each writes a dataset folder (see dataset.hpp), is deterministic
// for its seed (same options -> byte-identical files), reports progress and stops with Cancelled.
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "demea/geometry/mesh.hpp"
#include "demea/data/pose_space.hpp"
#include "demea/core/progress.hpp"
#include "demea/data/skinned_asset.hpp"

namespace demea {

// ---------------------------------------------------------------------------------------------
// Hands (like SynHand5M) and random poses of any skinned asset.
// ---------------------------------------------------------------------------------------------

// The WebXR generic left hand shipped in resources/hand/: resource_dir()/hand/generic-hand-left.glb
// (demea/core/install_paths.hpp: beside the installed program, or DEMEA_RESOURCE_DIR).
std::string default_hand_asset_path();

enum class Finger { thumb = 0, index, middle, ring, pinky };
constexpr int kFingerCount = 5;

// Joint angles of one finger in degrees. Fingers: base = MCP (flexion, spread), middle = PIP,
// distal = DIP. Thumb: base = CMC (opposition towards the palm, adduction across the palm),
// middle = MCP, distal = IP. Positive flexion curls towards the palm; positive spread moves towards
// the little-finger side.
struct FingerAngles {
  double base_flexion = 0, base_spread = 0, middle_flexion = 0, distal_flexion = 0;
};

struct HandPose {
  std::array<FingerAngles, kFingerCount> fingers{};
  std::string kind;  // "open", "fist", "point", "victory", "pinch", "relaxed" or "random"
};

// Anatomical limits (degrees) that every sampled pose respects.
struct FingerLimits {
  double base_flexion[2], base_spread[2], middle_flexion[2], distal_flexion[2];
};
const FingerLimits& hand_limits(Finger finger);

// One identity: size, palm length and width, and per-finger length, all as factors of the asset.
struct HandShape {
  double size = 1, palm_length = 1, palm_width = 1;
  std::array<double, kFingerCount> finger_length{1, 1, 1, 1, 1};
};

// The hand rig: the skinned asset re-parented into finger chains (the GLB's joints are all
// siblings), with flexion and spread axes found from the joint positions.
class HandModel {
 public:
  static HandModel load(const std::string& path);  // throws demea::Error when a WebXR joint is missing

  const SkinnedAsset& asset() const { return asset_; }
  // The asset reshaped to an identity: joint offsets scaled, mesh following by skinning.
  SkinnedAsset shaped(const HandShape& shape) const;
  // Posed vertices of a shaped asset (mesh space, the asset's units). The wrist stays fixed.
  Vertices pose(const SkinnedAsset& shaped_asset, const HandPose& pose) const;
  // Mesh-space position of a finger's tip joint for a pose.
  Eigen::Vector3d fingertip(const SkinnedAsset& shaped_asset, const HandPose& pose, Finger finger) const;
  // Unit palm normal pointing out of the palm (the side fingers curl to), at rest.
  const Eigen::Vector3d& palm_normal() const { return palm_normal_; }

 private:
  std::vector<Affine> pose_locals(const SkinnedAsset& shaped_asset, const HandPose& pose) const;
  struct Chain {
    int metacarpal = -1, base = -1, middle = -1, distal = -1, tip = -1;  // joint indices
    // Rotation axes in the joint's local frame.
    Eigen::Vector3d base_flexion_axis, base_spread_axis, middle_axis, distal_axis;
  };
  SkinnedAsset asset_;
  std::array<Chain, kFingerCount> chains_;
  int wrist_ = -1;
  Eigen::Vector3d palm_normal_, palm_lateral_, palm_length_axis_;
};

// Deterministic samples for (seed, index).
HandShape sample_hand_shape(uint64_t seed, int identity);
HandPose sample_hand_pose(uint64_t seed, int64_t index);

struct HandDatasetOptions {
  int64_t count = 10000;
  int identities = 5;
  double test_fraction = 0.1;
  uint64_t seed = 0;
  std::string asset_path;  // empty: default_hand_asset_path()
};

// Writes a dataset in mm. Sample i has identity i % identities and a pose of its own; the last
// round(count * test_fraction) samples form the test split (poses are independent, so this is a
// random split over poses, as the paper's 90k/10k SynHand5M split; every identity is in both).
void generate_hand_dataset(const std::string& out_dir, const HandDatasetOptions& options,
                           const Progress& progress = {});

struct PoseDatasetOptions {
  int64_t count = 1000;
  double scale = 1.0;            // multiplies max_degrees
  double max_degrees = 30.0;     // per-axis rotation limit of every non-root joint
  double test_fraction = 0.1;
  uint64_t seed = 0;
  std::string units = "m";       // the asset's units (recorded, not converted)
  bool use_clips = false;        // the asset's own animation frames first (see below)
  // The file's own vertices (with_source_vertices: seam duplicates kept), not the welded ones.
  bool source_vertices = false;
  // Empty: automatic (default_pose_space). See demea/data/pose_space.hpp for each space.
  std::optional<PoseSpace> space;
  std::vector<std::string> clip_files;  // more clips for the rig, read with load_clips_onto
  int correlated_factors = 8;
  // The skin stretch of a pose: the 99th percentile over its edges of the relative length change
  // against the rest pose. Drawn poses stay within this (0: no limit), clip frames are kept as
  // they are: each joint first keeps the share of its turn that its skin takes alone (its reach,
  // from turns about each axis), then a pose still beyond the limit is eased toward rest as a whole.
  // Why: +-30 degrees on every joint tears low-polygon skins (mrfixit.iqm: 1% of the edges have a
  // relative length change of 1.7 or more, the worst 23, where the asset's own clips reach 0.5 and
  // 3.1), which no smooth deformation, so no ED graph, can follow. 0.25, taken per pose, is below
  // the clips' own 99th percentile of 0.42-0.52 pooled over their frames.
  double max_skin_stretch = 0.25;
};

// Clip frames (the asset's and those of its clip files) from which the automatic pose space
// replays clips rather than drawing poses. A judgement: 300 frames are 10 s at 30 fps, a few
// clips; fewer and a model learns little beyond one or two motions, so they join drawn poses.
// (assimp-testmodels: BCN_Epileptic.X has 100 frames, Testwuson.X 138.)
constexpr int64_t kEnoughClipFrames = 300;

// The automatic choice: clips when use_clips and there are at least kEnoughClipFrames frames,
// else correlated. `reason` (may be null) says why in a few words for the summary.
PoseSpace default_pose_space(int64_t clip_frames, bool use_clips, std::string* reason = nullptr);

// Poses of any skinned asset in a pose space (demea/data/pose_space.hpp), labelled with the clip's name
// or the pose space's. Generative spaces: with use_clips, the frames of the animation clips come
// first (all of them, or an even spread of them when they are more than half the training
// samples), then poses drawn by PoseSampler; the test split is the last samples (drawn poses).
// The clips space: only clip frames (an even spread of `count` of them when there are more), and
// an even spread of them is the test split; throws demea::Error naming the asset when there are
// fewer than 10 frames. Same split rule as the hand dataset otherwise; the template is the skinned
// rest mesh. The provenance records the pose space (requested and used, with the sampler's
// summary), the clip files and the asset's up direction (stated by the file, else detected).
void generate_pose_dataset(const std::string& asset_path, const std::string& out_dir,
                           const PoseDatasetOptions& options, const Progress& progress = {});

// ---------------------------------------------------------------------------------------------
// Cloth (like the textureless cloth set): a square sheet simulated with Bullet soft bodies.
// ---------------------------------------------------------------------------------------------

// Tumbling: the sheet falls onto obstacles, pinned or free, in wind; large global rotations.
// Held: two kinematic grips hold two corners, the top edge's two ends or two opposite corners and
// push, pull, lift and twist the sheet in front of a camera, with little global rotation (like
// the paper's real cloth set, a sheet deformed by hand).
enum class ClothMode { tumbling, held };
const char* to_string(ClothMode mode);
ClothMode cloth_mode_from_string(const std::string& name);  // throws demea::Error for other names

struct ClothOptions {
  ClothMode mode = ClothMode::tumbling;
  int count = 3861;                // accepted meshes in total (train + test)
  uint64_t seed = 1;
  double test_fraction = 0.18;     // share of whole sequences held out for testing
  int resolution = 31;             // vertices per side (31 x 31 = 961)
  double side_m = 0.5;             // simulated in metres, written in millimetres
  double seconds = 3.0;            // simulated time per sequence
  int steps_per_second = 120;      // frame step 1/steps_per_second
  int substeps = 2;                // Bullet steps per frame step
  int frames_per_sequence = 24;    // frames sampled evenly after the first 0.25 s
  double max_edge_stretch = 0.10;  // keep a frame when every |l - l0| / l0 is below this
  int threads = 0;                 // sequences simulated at once; 0: one per core. Output is the
                                   // same for any count (sequence k depends only on seed and k).
};

// The flat template: resolution x resolution vertices, vertex (ix, iy) at index iy * resolution +
// ix with position ((ix / (r-1) - 0.5) * side, (iy / (r-1) - 0.5) * side, 0) in millimetres, two
// triangles per cell, CCW seen from +z.
TriMesh cloth_template(int resolution, double side_mm);

// One simulated sequence in millimetres, y up, centred on its centroid per frame.
struct ClothSequence {
  std::vector<Vertices> frames;          // template vertex order
  std::vector<double> max_edge_stretch;  // per frame, over every template edge (incl. diagonals)
  std::vector<int> pinned;               // template indices held fixed
  std::string setup;                     // "pins=corner wind=1.8m/s obstacles=sphere,box"
};

// Simulates sequence number `sequence` of the run seeded with options.seed (its own random stream,
// so sequences do not depend on each other). Frames are returned before the stretch filter.
ClothSequence simulate_cloth_sequence(const ClothOptions& options, int sequence);

struct ClothReport {
  int sequences = 0, train_sequences = 0, test_sequences = 0;
  long long simulated_frames = 0, rejected_frames = 0, train = 0, test = 0;
  double seconds = 0;
};

// Simulates sequences until options.count frames passed the stretch filter and writes the
// dataset to out_dir (created), units mm. The k-th sequence that keeps any frame is held out for
// testing when floor((k+1) f + 1/2) > floor(k f + 1/2) for f = test_fraction, so whole sequences are train or
// test and sequences rejected entirely do not shift the split. Every
// tenth training sequence forms the validation rule's held-out set.
ClothReport generate_cloth_dataset(const std::string& out_dir, const ClothOptions& options,
                                   const Progress& progress = {});

// ---------------------------------------------------------------------------------------------
// Body: the Red Eclipse player (Debian package redeclipse-data, CC-BY-SA-3.0).
// ---------------------------------------------------------------------------------------------

// Downloads redeclipse-data with `apt-get download` into download_dir (reused when the .deb or
// the extracted files are already there) and extracts only the player actor files below it.
// Returns the actors folder (".../data/actors/player"). Throws demea::Error when apt-get or
// dpkg-deb fail.
std::string fetch_redeclipse_actors(const std::string& download_dir, const Progress& progress = {});

struct BodyOptions {
  std::string actors_dir;           // folder holding male/, female/ and the clip *.iqm files
  uint64_t seed = 1;
  int extra_identities = 4;         // made from male and female by bone-length and girth scaling
  int random_poses_per_identity = 300;
  double random_pose_degrees = 12;  // standard deviation of the per-joint random rotation
  double height_m = 1.80;           // male model height after conversion to metres
};

struct BodyIdentity {
  std::string name;
  SkinnedAsset asset;                     // rest mesh and skeleton in metres, y up
  std::vector<double> translation_scale;  // per joint: clip translations are scaled by this
};

// The player models: male, female, then options.extra_identities derived ones (alternately from
// male and female), all with the same topology; throws demea::Error when male and female differ
// in topology or skeleton.
std::vector<BodyIdentity> load_body_identities(const BodyOptions& options);

// Scales bone j's length by bone_scale[j] (its children's offsets, a root's own offset, and along
// the bone axis = the joint's local y the vertices it moves) and its girth by girth_scale[j]
// (vertices move radially from the bone axis, blended by their skin weights). One entry per joint.
SkinnedAsset scale_body(const SkinnedAsset& asset, const std::vector<double>& bone_scale,
                        const std::vector<double>& girth_scale);

// Reads every clip *.iqm in options.actors_dir (sorted by file name) and converts it to the
// identities' frame (metres, y up). Clips whose skeleton parents joints differently (three rocket
// clips, two fingers) are re-expressed under `skeleton`'s parents, keeping every joint's global
// transform; files with other joint names are left out and named in `skipped`.
std::vector<AnimationClip> load_body_clips(const BodyOptions& options,
                                           const std::vector<Joint>& skeleton,
                                           std::vector<std::string>* skipped = nullptr);

// Vertices of the identity in the pose `local` (clip translations retargeted to its bones).
Vertices pose_body(const BodyIdentity& identity, const std::vector<Affine>& local);

struct BodyReport {
  int vertices = 0, joints = 0, clips = 0, clip_frames = 0, identities = 0;
  std::vector<std::string> test_identities, test_clips, skipped_clips;
  long long train = 0, test = 0;
  double seconds = 0;
};

// Every clip frame and options.random_poses_per_identity random poses on every identity, units m.
// Test set: every sample of the held-out identities (the first derived from male and from female)
// plus 10% of the moving clips on every identity (as the paper split DFaust); random poses start
// from training-clip frames only.
BodyReport generate_body_dataset(const std::string& out_dir, const BodyOptions& options,
                                 const Progress& progress = {});

}  // namespace demea
