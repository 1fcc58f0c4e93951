// demea train's distributed and device options: refused with a clear message before any data is
// read (the data and template named here do not exist).
#include <gtest/gtest.h>

#include "cli_run.hpp"

namespace {

using demea::testing::run_cli;

const std::string kTrain = "train --data no-data --template no-template.ply --latent 4 --out /tmp/never.demea ";

TEST(CliTrain, ARankOutsideTheWorldIsRefused) {
  const auto r = run_cli(kTrain + "--world-size 2 --rank 2");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("rank 2 is outside 0..1"), std::string::npos) << r.err;
}

TEST(CliTrain, AMasterWithoutAPortIsRefused) {
  const auto r = run_cli(kTrain + "--world-size 2 --rank 0 --master 127.0.0.1");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("expected ADDR:PORT"), std::string::npos) << r.err;
}

TEST(CliTrain, AMalformedEnvironmentVariableIsNamed) {
  const auto r = run_cli(kTrain, "RANK=first ");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("RANK='first'"), std::string::npos) << r.err;
}

TEST(CliTrain, CudaFailsAtStartWithAClearMessageOnThisCpuOnlyBuild) {
  const auto r = run_cli(kTrain + "--device cuda");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("no CUDA support"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("no-data"), std::string::npos) << "the device is checked before the data is read";
}

}  // namespace
