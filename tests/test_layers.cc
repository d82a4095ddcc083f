// The layer rule of docs/ARCHITECTURE.md: scripts/check_layers.sh passes on
// this tree, and fails (naming file and line) on a copy of the layer table
// with an upward include, a sideways include and a folder the table lacks.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

namespace {

namespace fs = std::filesystem;

struct ScriptResult {
  int exit_code = -1;
  std::string output;
};

ScriptResult CheckLayers(const fs::path& root) {
  const std::string command = "bash " + (fs::path(SCENEGLUE_SOURCE_DIR) / "scripts" / "check_layers.sh").string() +
                              " " + root.string() + " 2>&1";
  ScriptResult result;
  FILE* pipe = popen(command.c_str(), "r");
  std::array<char, 4096> buffer{};
  while (pipe && fgets(buffer.data(), buffer.size(), pipe)) result.output += buffer.data();
  const int status = pipe ? pclose(pipe) : -1;
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

void WriteFile(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream(path) << text;
}

// A tree with the real layer table and a few files that obey it.
fs::path MakeTree(const std::string& name) {
  const fs::path root = fs::temp_directory_path() / ("sceneglue_layers_" + name);
  fs::remove_all(root);
  fs::create_directories(root / "docs");
  fs::copy_file(fs::path(SCENEGLUE_SOURCE_DIR) / "docs" / "ARCHITECTURE.md", root / "docs" / "ARCHITECTURE.md");
  WriteFile(root / "util" / "error.h", "#pragma once\n#include <string>\n");
  WriteFile(root / "matcher" / "nn_matcher.h", "#pragma once\n#include \"util/error.h\"\n#include \"matcher/x.h\"\n");
  WriteFile(root / "pipelines" / "match.cc", "#include \"matcher/nn_matcher.h\"\n#include \"scene/camera_models.h\"\n");
  return root;
}

TEST(ArchitectureLayers, NoIncludeInThisTreeRunsUpALayer) {
  const ScriptResult r = CheckLayers(SCENEGLUE_SOURCE_DIR);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("no include runs up a layer"), std::string::npos) << r.output;
}

TEST(ArchitectureLayers, AnOrderlyCopyPasses) {
  const fs::path root = MakeTree("clean");
  const ScriptResult r = CheckLayers(root);
  EXPECT_EQ(r.exit_code, 0) << r.output;
}

TEST(ArchitectureLayers, APlantedUpwardIncludeFailsNamingFileAndLine) {
  const fs::path root = MakeTree("upward");
  WriteFile(root / "util" / "planted.h", "#pragma once\n#include <vector>\n#include \"pipelines/sfm.h\"\n");
  const ScriptResult r = CheckLayers(root);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("util/planted.h:3: util/ (layer 0) includes pipelines/ (layer 7)"), std::string::npos)
      << r.output;
}

TEST(ArchitectureLayers, AnIncludeAcrossOneLayerFails) {
  const fs::path root = MakeTree("sideways");
  WriteFile(root / "matcher" / "planted.cc", "#include \"colmap_bridge/database.h\"\n");
  const ScriptResult r = CheckLayers(root);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("matcher/planted.cc:1: matcher/ (layer 5) includes colmap_bridge/ (layer 5)"),
            std::string::npos)
      << r.output;
}

TEST(ArchitectureLayers, AFolderMissingFromTheTableFails) {
  const fs::path root = MakeTree("unlisted");
  WriteFile(root / "newstage" / "a.h", "#include \"util/error.h\"\n");
  WriteFile(root / "util" / "b.h", "#include \"nowhere/c.h\"\n");
  const ScriptResult r = CheckLayers(root);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("newstage/: not in the layer table"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("util/b.h:1: includes nowhere/, which is not in the layer table"), std::string::npos)
      << r.output;
}

}  // namespace
