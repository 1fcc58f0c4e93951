// A generated hand dataset can be made again from its provenance (demea/data/dataset_recipe.hpp).
#include <gtest/gtest.h>

#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "demea/data/dataset.hpp"
#include "demea/data/dataset_recipe.hpp"
#include "demea/core/error.hpp"
#include "demea/data/generators.hpp"

namespace {

using namespace demea;
namespace fs = std::filesystem;

std::string slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

fs::path temp_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("demea_recipe_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(dir);
  return dir;
}

TEST(DatasetRecipe, RegeneratesTheSameHandDatasetFromItsProvenance) {
  const fs::path original = temp_dir("original"), again = temp_dir("again") / "nested" / "hands";
  HandDatasetOptions options;
  options.count = 30;
  options.seed = 7;
  options.identities = 3;
  generate_hand_dataset(original.string(), options);
  const auto recipe = dataset_recipe(Dataset::open(original.string()).meta().provenance);
  ASSERT_TRUE(recipe.has_value());
  EXPECT_EQ(recipe->seed, 7u);
  EXPECT_EQ(recipe->count, 30);
  EXPECT_EQ(recipe->identities, 3);
  EXPECT_EQ(recipe->command_line(), "demea data hand --count 30 --seed 7 --identities 3 --test-fraction 0.1");
  EXPECT_EQ(recipe->folder_name(), "hand-30-seed7");
  EXPECT_FALSE(dataset_matches_recipe(again.string(), *recipe));

  regenerate_dataset(*recipe, again.string());
  EXPECT_TRUE(dataset_matches_recipe(again.string(), *recipe));
  EXPECT_EQ(slurp(original / "test.npy"), slurp(again / "test.npy"));
  EXPECT_EQ(slurp(original / "train.npy"), slurp(again / "train.npy"));
  EXPECT_THROW(regenerate_dataset(*recipe, again.string()), Error);  // never over a dataset
  fs::remove_all(original);
  fs::remove_all(temp_dir("again"));
}

TEST(DatasetRecipe, OnlyTheShippedHandGeneratorWithSeedAndCountIsRerun) {
  const nlohmann::json hand = {{"generator", "demea data hand"}, {"seed", 1},          {"count", 10000},
                               {"identities", 5},                {"test_fraction", 0.1}, {"asset", "generic-hand-left.glb"}};
  EXPECT_TRUE(dataset_recipe(hand).has_value());
  auto other_asset = hand;
  other_asset["asset"] = "my-hand.glb";
  EXPECT_FALSE(dataset_recipe(other_asset).has_value());
  auto no_seed = hand;
  no_seed.erase("seed");
  EXPECT_FALSE(dataset_recipe(no_seed).has_value());
  EXPECT_FALSE(dataset_recipe({{"generator", "demea data cloth"}, {"seed", 1}, {"count", 10}}).has_value());
  EXPECT_FALSE(dataset_recipe(nlohmann::json::array()).has_value());
}

TEST(DatasetRecipe, CancellingLeavesNoPartialDataset) {
  const fs::path dir = temp_dir("cancelled");
  DatasetRecipe recipe{"demea data hand", 1, 600, 2, 0.1};
  std::atomic<bool> cancel{false};
  Progress progress;
  progress.cancel = &cancel;
  progress.report = [&cancel](long long done, long long, const std::string&) {
    if (done > 0) cancel = true;  // cancel after the first chunk
    return true;
  };
  EXPECT_THROW(regenerate_dataset(recipe, dir.string(), progress), Cancelled);
  EXPECT_FALSE(fs::exists(dir));
  for (const auto& entry : fs::directory_iterator(dir.parent_path()))
    EXPECT_EQ(entry.path().filename().string().rfind(dir.filename().string() + ".partial", 0), std::string::npos)
        << entry.path();
}

}  // namespace
