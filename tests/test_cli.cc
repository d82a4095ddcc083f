// The `sceneglue` executable end to end: version, help, model-info on the
// fixture weights, the demo, and one-line errors with nothing written.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <fstream>

#include "cli_runner.h"
#include "test_paths.h"

namespace sceneglue {
namespace {

using testing::RunCli;

size_t CountLines(const std::string& text) { return std::count(text.begin(), text.end(), '\n'); }

TEST(Cli, VersionAndHelp) {
  const auto version = RunCli("--version");
  EXPECT_EQ(version.exit_code, 0);
  EXPECT_NE(version.output.find("sceneglue 0."), std::string::npos) << version.output;
  for (const std::string sub : {"model-info", "demo-matching", "demo"}) {
    const auto help = RunCli(sub + " --help");
    EXPECT_EQ(help.exit_code, 0) << sub;
    EXPECT_NE(help.output.find("--"), std::string::npos) << help.output;
  }
  EXPECT_NE(RunCli("").exit_code, 0);  // a subcommand is required
  EXPECT_NE(RunCli("no-such-command").exit_code, 0);
}

TEST(Cli, UnknownSubcommandsAndFlagsAreNamedWithTheClosestKnownNames) {
  const auto command = RunCli("extrct --images x");
  EXPECT_EQ(command.exit_code, 1);
  EXPECT_NE(command.output.find("unknown subcommand 'extrct' of `sceneglue`; did you mean extract?"), std::string::npos)
      << command.output;
  const auto nested = RunCli("eval relpos --pairs p");
  EXPECT_NE(nested.output.find("unknown subcommand 'relpos' of `sceneglue eval`; did you mean relpose"),
            std::string::npos)
      << nested.output;
  const auto flag = RunCli("extract --images x --max-keypoint 10 --out y.h5");
  EXPECT_EQ(flag.exit_code, 1);
  EXPECT_NE(flag.output.find("unknown flag --max-keypoint of `sceneglue extract`; did you mean --max-keypoints?"),
            std::string::npos)
      << flag.output;
  // A flag of another command is named even where nothing is close (it used to say only "--images is required").
  const auto colmap = RunCli("extract --database_path x --out y.h5");
  EXPECT_NE(colmap.output.find("unknown flag --database_path of `sceneglue extract`"), std::string::npos)
      << colmap.output;
  // COLMAP's spelling of a flag the command has is an alias: the run goes on to check its value.
  const auto alias = RunCli("extract --image_path no_such_folder --out y.h5");
  EXPECT_EQ(alias.exit_code, 1);
  EXPECT_EQ(alias.output.find("unknown"), std::string::npos) << alias.output;
  EXPECT_NE(alias.output.find("no_such_folder"), std::string::npos) << alias.output;
  // Known flags only: no hint, just the parser's message.
  const auto missing = RunCli("extract --out y.h5");
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_EQ(missing.output.find("unknown"), std::string::npos) << missing.output;
  EXPECT_NE(missing.output.find("--images"), std::string::npos) << missing.output;
}

TEST(Cli, ModelInfoCountsTheFixtureWeights) {
  const auto weights = testing::FixturesDir() / "small_weights.safetensors";
  if (!std::filesystem::exists(weights)) GTEST_SKIP() << "fixtures not found: " << weights;
  const auto r = RunCli("model-info --weights " + weights.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("kind:    sceneglue"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("270377"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("gnn.PF.blocks.1"), std::string::npos) << r.output;
}

TEST(Cli, ModelInfoSetsTheMatchThresholdAndKeepsTheTensors) {
  const auto weights = testing::FixturesDir() / "small_weights.safetensors";
  if (!std::filesystem::exists(weights)) GTEST_SKIP() << "fixtures not found: " << weights;
  const auto out = testing::ScratchDir("cli_threshold") / "tuned.safetensors";
  const auto r =
      RunCli("model-info --weights " + weights.string() + " --set-match-threshold 0.35 --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto info = RunCli("model-info --weights " + out.string());
  ASSERT_EQ(info.exit_code, 0) << info.output;
  EXPECT_NE(info.output.find("\"match_threshold\":0.35"), std::string::npos) << info.output;
  EXPECT_NE(info.output.find("270377"), std::string::npos) << info.output;  // same parameters
  const auto bad = RunCli("model-info --weights " + weights.string() + " --set-match-threshold 1.5 --out " +
                          (out.parent_path() / "bad.safetensors").string());
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.output.find("match_threshold must lie in [0, 1]"), std::string::npos) << bad.output;
  EXPECT_FALSE(std::filesystem::exists(out.parent_path() / "bad.safetensors"));
}

TEST(Cli, BadFilesAndArgumentsFailWithOneLine) {
  const auto dir = testing::ScratchDir("cli_errors");
  const auto corrupt = dir / "corrupt.safetensors";
  std::ofstream(corrupt) << "definitely not safetensors";
  auto r = RunCli("model-info --weights " + corrupt.string());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_EQ(CountLines(r.output), 1u) << r.output;
  EXPECT_NE(r.output.find("corrupt.safetensors"), std::string::npos) << r.output;

  r = RunCli("model-info --weights " + (dir / "missing.safetensors").string());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("missing.safetensors"), std::string::npos) << r.output;

  r = RunCli("demo-matching --max-keypoints 0");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("max-keypoints"), std::string::npos) << r.output;
}

TEST(Cli, DemoMatchesAndSavesItsImages) {
  const auto dir = testing::ScratchDir("cli_demo");
  const auto r = RunCli("demo-matching --seed 3 --save " + (dir / "out").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("[3/3]"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("correct (precision"), std::string::npos) << r.output;
  for (const char* name : {"image0.png", "image1.png", "matches.png"}) {
    EXPECT_TRUE(std::filesystem::exists(dir / "out" / name)) << name;
  }
}

TEST(Cli, DemoRefusesWeightsOfAnotherDescriptorSizeAndWritesNothing) {
  const auto weights = testing::FixturesDir() / "small_weights.safetensors";
  if (!std::filesystem::exists(weights)) GTEST_SKIP() << "fixtures not found: " << weights;
  const auto dir = testing::ScratchDir("cli_demo_mismatch");
  const auto r = RunCli("demo-matching --weights " + weights.string() + " --save " + (dir / "out").string());
  EXPECT_NE(r.exit_code, 0);
  // SIFT gives 128-d descriptors; the fixture model expects 64.
  EXPECT_NE(r.output.find("128-d descriptors but the weights expect descriptor_dim 64"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "out"));
}

}  // namespace
}  // namespace sceneglue
