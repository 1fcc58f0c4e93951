#pragma once
// Importers that turn published mesh collections into dataset folders (see dataset.hpp).
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "demea/core/progress.hpp"

namespace demea {

struct MeshFolderImportOptions {
  // A sample is a test sample when a pattern (shell glob) matches its identity, its sequence or
  // "identity/sequence".
  std::vector<std::string> test_patterns;
  bool coma_split = false;  // also test: the expressions high_smile and mouth_extreme (CoMA)
  std::string units = "m";
};

// A folder tree of registered meshes with one topology, laid out identity/sequence/*.ply (CoMA)
// (OBJ, OFF, STL too; deeper folders join into the sequence name). Frames are sorted naturally by
// file name ("frame2" before "frame10"). The template is the first mesh in that order. Throws
// demea::Error naming the file whose topology differs. Returns a summary (counts per split).
nlohmann::json import_mesh_folder(const std::string& dir, const std::string& out_dir,
                                  const MeshFolderImportOptions& options, const Progress& progress = {});

// DFaust registrations (registrations_m.hdf5 / registrations_f.hdf5): one dataset per
// "subject_sequence" of shape vertices x 3 x frames, plus "faces". The paper's split: test =
// identities 50004 and 50002 plus the sequences one_leg_jump and chicken_wings. Units m. The
// template is the first frame of the first training sequence.
nlohmann::json import_dfaust(const std::vector<std::string>& files, const std::string& out_dir,
                             const Progress& progress = {});

// "a2b" < "a10b": digit runs compare by value.
bool natural_less(const std::string& a, const std::string& b);

}  // namespace demea
