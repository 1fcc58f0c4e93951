#include "demea/data/dataset_recipe.hpp"

#include <unistd.h>

#include <filesystem>
#include <sstream>
#include <system_error>

#include "demea/data/dataset.hpp"
#include "demea/core/error.hpp"
#include "demea/data/generators.hpp"

namespace demea {

namespace fs = std::filesystem;

namespace {

constexpr const char* kHandGenerator = "demea data hand";
constexpr const char* kShippedHandAsset = "generic-hand-left.glb";

}  // namespace

std::string DatasetRecipe::command_line() const {
  std::ostringstream out;
  out << generator << " --count " << count << " --seed " << seed << " --identities " << identities
      << " --test-fraction " << test_fraction;
  return out.str();
}

std::string DatasetRecipe::folder_name() const {
  return "hand-" + std::to_string(count) + "-seed" + std::to_string(seed);
}

std::optional<DatasetRecipe> dataset_recipe(const nlohmann::json& provenance) {
  if (!provenance.is_object() || provenance.value("generator", std::string()) != kHandGenerator) return std::nullopt;
  if (provenance.value("asset", std::string(kShippedHandAsset)) != kShippedHandAsset) return std::nullopt;
  const auto is_count = [&](const char* key) { return provenance.contains(key) && provenance[key].is_number_integer(); };
  if (!is_count("seed") || !is_count("count") || !is_count("identities") || !provenance.contains("test_fraction") ||
      !provenance["test_fraction"].is_number())
    return std::nullopt;
  DatasetRecipe recipe;
  recipe.generator = kHandGenerator;
  recipe.seed = provenance["seed"].get<uint64_t>();
  recipe.count = provenance["count"].get<int64_t>();
  recipe.identities = provenance["identities"].get<int>();
  recipe.test_fraction = provenance["test_fraction"].get<double>();
  if (recipe.count < 1 || recipe.identities < 1) return std::nullopt;
  return recipe;
}

bool dataset_matches_recipe(const std::string& dir, const DatasetRecipe& recipe) {
  std::error_code error;
  if (!fs::is_regular_file(fs::path(dir) / "meta.json", error)) return false;
  try {
    const auto found = dataset_recipe(Dataset::open(dir).meta().provenance);
    return found && found->seed == recipe.seed && found->count == recipe.count &&
           found->identities == recipe.identities && found->test_fraction == recipe.test_fraction;
  } catch (const std::exception&) {
    return false;  // not a readable dataset
  }
}

void regenerate_dataset(const DatasetRecipe& recipe, const std::string& dir, const Progress& progress) {
  if (recipe.generator != kHandGenerator) throw Error(dir, "cannot regenerate a dataset of '" + recipe.generator + "'");
  const fs::path target(dir);
  std::error_code error;
  if (fs::exists(target / "meta.json", error)) throw Error(dir, "already holds a dataset");
  const fs::path partial = target.string() + ".partial-" + std::to_string(::getpid());
  fs::remove_all(partial, error);
  HandDatasetOptions options;
  options.count = recipe.count;
  options.identities = recipe.identities;
  options.test_fraction = recipe.test_fraction;
  options.seed = recipe.seed;
  try {
    generate_hand_dataset(partial.string(), options, progress);
    if (fs::is_directory(target, error) && fs::is_empty(target, error)) fs::remove(target, error);
    fs::rename(partial, target, error);
    if (error) throw Error(dir, "cannot move the generated dataset into place: " + error.message());
  } catch (...) {
    fs::remove_all(partial, error);
    throw;
  }
}

}  // namespace demea
