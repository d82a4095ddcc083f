#include "util/stage_runner.h"

#include <chrono>
#include <filesystem>
#include <iomanip>
#include <iostream>

#include "util/error.h"
#include "util/file_utils.h"
#include "util/progress.h"

namespace sceneglue {

StageRunner::StageRunner(std::string pipeline, int num_stages)
    : pipeline_(std::move(pipeline)), num_stages_(num_stages) {
  SG_CHECK(num_stages > 0, "stage runner: num_stages must be > 0");
}

void StageRunner::Run(const std::string& name, const std::function<bool()>& is_done,
                      const std::function<std::string()>& body) {
  SG_CHECK(static_cast<int>(stages_.size()) < num_stages_, pipeline_, ": more stages than the ", num_stages_,
           " announced");
  Stage stage;
  stage.name = name;
  std::cout << "[" << stages_.size() + 1 << "/" << num_stages_ << "] " << name;
  if (is_done && is_done()) {
    stage.skipped = true;
    stage.result = "already complete";
    std::cout << " (skipped: already complete)\n";
  } else {
    std::cout << "\n" << std::flush;
    const auto start = std::chrono::steady_clock::now();
    try {
      stage.result = body();
    } catch (const Error& e) {
      SG_THROW(pipeline_, " stage '", name, "': ", e.what());
    }
    stage.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::cout << "    " << stage.result << " (" << FormatDuration(stage.seconds) << ")\n";
  }
  stages_.push_back(stage);
}

void StageRunner::RunMarked(const std::string& name, const std::string& marker_path,
                            const std::function<std::string()>& body) {
  Run(
      name, [&] { return std::filesystem::exists(marker_path); },
      [&] {
        std::string result = body();
        const std::filesystem::path parent = std::filesystem::path(marker_path).parent_path();
        if (!parent.empty()) std::filesystem::create_directories(parent);
        WriteTextFileAtomically(marker_path, "ok\n");
        return result;
      });
}

nlohmann::json StageRunner::ToJson() const {
  nlohmann::json stages = nlohmann::json::array();
  for (const Stage& s : stages_) {
    stages.push_back({{"name", s.name}, {"seconds", s.seconds}, {"skipped", s.skipped}, {"result", s.result}});
  }
  return stages;
}

double StageRunner::TotalSeconds() const {
  double total = 0;
  for (const Stage& s : stages_) total += s.seconds;
  return total;
}

void StageRunner::PrintSummary() const {
  std::cout << pipeline_ << " summary:\n";
  for (size_t i = 0; i < stages_.size(); ++i) {
    const Stage& s = stages_[i];
    std::cout << "  " << i + 1 << ". " << std::left << std::setw(14) << s.name << std::right << std::setw(9)
              << (s.skipped ? "skipped" : FormatDuration(s.seconds)) << "  " << s.result << "\n";
  }
  std::cout << "  total " << FormatDuration(TotalSeconds()) << "\n";
}

}  // namespace sceneglue
