#pragma once
// A generated dataset can be made again from the provenance it records (meta.json, copied into
// every bundle trained on it): the generator, its seed and count. Studio uses this when a bundle's
// test set is not on this machine, e.g. the shipped demo models on a fresh install.
#include <cstdint>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "demea/core/progress.hpp"

namespace demea {

struct DatasetRecipe {
  std::string generator;  // "demea data hand": the only generator that is rerun (it takes seconds)
  uint64_t seed = 0;
  int64_t count = 0;
  int identities = 0;
  double test_fraction = 0;

  // The equivalent command line, "demea data hand --count 10000 --seed 1 ...", to show the user.
  std::string command_line() const;
  // A folder name for the dataset, "hand-10000-seed1".
  std::string folder_name() const;
};

// The recipe when `provenance` is a hand dataset's (generator "demea data hand" on the shipped
// asset, with seed, count, identities and test fraction); nullopt for any other provenance.
std::optional<DatasetRecipe> dataset_recipe(const nlohmann::json& provenance);

// Whether `dir` holds a complete dataset whose provenance is `recipe`'s.
bool dataset_matches_recipe(const std::string& dir, const DatasetRecipe& recipe);

// Generates the dataset into `dir` (created; it must not already hold a dataset). The files are
// written into a sibling folder and renamed to `dir` when complete, so a failure or a cancellation
// (demea::Cancelled) leaves no partial dataset at `dir`. Errors name the folder.
void regenerate_dataset(const DatasetRecipe& recipe, const std::string& dir, const Progress& progress = {});

}  // namespace demea
