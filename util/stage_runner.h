// Pipelines as numbered, skippable, timed stages: "[i/N] name" banners, a
// stage is skipped when its output is already complete (so a rerun after a
// crash resumes), and a final summary with each stage's wall time.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace sceneglue {

class StageRunner {
 public:
  StageRunner(std::string pipeline, int num_stages);

  // Prints the banner; runs `body` unless `is_done()` says the output is
  // complete. `body` returns a one-line result for the summary.
  void Run(const std::string& name, const std::function<bool()>& is_done, const std::function<std::string()>& body);

  // For a stage whose output cannot tell by itself that it is complete (a
  // database filled in several transactions): skipped when the marker file
  // exists; the marker is written atomically after `body` succeeded.
  void RunMarked(const std::string& name, const std::string& marker_path, const std::function<std::string()>& body);

  // Stage name, seconds, skipped, result.
  nlohmann::json ToJson() const;
  void PrintSummary() const;
  double TotalSeconds() const;

 private:
  struct Stage {
    std::string name;
    double seconds = 0;
    bool skipped = false;
    std::string result;
  };
  std::string pipeline_;
  int num_stages_;
  std::vector<Stage> stages_;
};

}  // namespace sceneglue
