// Regression tests for what coverage-guided fuzzing (tests/fuzz, issue 17) found in readers outside
// demea_core (the IQM plugin, bundles): the fuzzer's input, committed under
// tests/data/fuzz-findings/, must now be refused with a demea::Error naming the file.
#include <gtest/gtest.h>

#include <string>

#include "demea/core/error.hpp"
#include "demea/data/skinned_asset.hpp"

namespace {

const std::string kFindings = std::string(DEMEA_TEST_DATA_DIR) + "/fuzz-findings/";

template <typename Read>
void expect_refusal(const std::string& path, Read read, const std::string& problem) {
  try {
    read(path);
    ADD_FAILURE() << path << " was accepted";
  } catch (const demea::Error& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind(path, 0), 0u) << what;
    EXPECT_NE(what.find(problem), std::string::npos) << what;
  }
}

// An animation-only IQM (no joints) whose pose 0 names pose 1 as its parent: the reader took the
// hierarchy from the poses unchecked, and posing the rig failed later without naming the file.
TEST(EngineFuzzFindings, IqmPoseParentAfterItsChildIsRefused) {
  expect_refusal(kFindings + "iqm-pose-parent-after-child.iqm",
                 [](const std::string& p) { demea::load_skinned_asset(p); }, "parents must come first");
}

// Hang and memory: an IQM whose poses animate no channel (frames take no bytes) with a clip of
// 655360 frames (and a header promising 570 million) was decoded frame by frame.
TEST(EngineFuzzFindings, IqmFramesWithoutChannelsAreBounded) {
  expect_refusal(kFindings + "iqm-frames-without-channels.iqm",
                 [](const std::string& p) { demea::load_skinned_asset(p); }, "joint transforms");
}

}  // namespace
