// Runs the `colmap` binary as a subprocess: finds it, reads its version,
// picks the option names that version uses, runs it headless, streams its
// log, and turns a failure into an Error carrying the tail of that log.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "colmap_bridge/database_layout.h"

namespace sceneglue {

struct ColmapVersion {
  int major = 0;
  int minor = 0;
  bool AtLeast(int major_, int minor_) const { return major > major_ || (major == major_ && minor >= minor_); }
  std::string ToString() const { return std::to_string(major) + "." + std::to_string(minor); }
};

struct ColmapRunnerOptions {
  std::string binary;            // empty: `colmap` from PATH
  std::string log_path;          // COLMAP's output is appended here (empty: not kept)
  bool echo = false;             // also copy COLMAP's output to our stderr
  size_t error_tail_lines = 25;  // lines of COLMAP's log quoted in an error

  void Check() const;
};

// Verification options; names differ by version (SiftMatching.* in 3.8,
// TwoViewGeometry.* from 3.9). Defaults are HLoc's (FORMATS.md §10).
struct ColmapVerificationOptions {
  int max_num_trials = 20000;
  double min_inlier_ratio = 0.1;
  double max_error = 4.0;  // pixels
  int min_num_inliers = 15;
  int num_threads = -1;

  void Check() const;
};

class ColmapRunner {
 public:
  // Throws Error when the binary is not found or does not run.
  explicit ColmapRunner(const ColmapRunnerOptions& options);

  const ColmapVersion& Version() const { return version_; }
  const std::string& Binary() const { return binary_; }
  const std::string& LogPath() const { return options_.log_path; }

  // Runs `colmap <command> --key value ...`. Returns COLMAP's output; throws
  // Error with the command line, exit status and the log's tail on failure.
  std::string Run(const std::string& command, const std::vector<std::pair<std::string, std::string>>& options) const;

  // matches_importer --match_type pairs: verifies the stored matches of the
  // listed pairs (names as in the database) into two_view_geometries.
  void VerifyMatches(const std::string& database, const std::string& pairs_file,
                     const ColmapVerificationOptions& options) const;
  // mapper into `output_dir` (its models 0, 1, ...).
  void Map(const std::string& database, const std::string& image_dir, const std::string& output_dir,
           const std::vector<std::pair<std::string, std::string>>& extra = {}) const;
  void TriangulatePoints(const std::string& database, const std::string& image_dir, const std::string& input_model,
                         const std::string& output_model,
                         const std::vector<std::pair<std::string, std::string>>& extra = {}) const;

  // Verification option name prefix for this version.
  std::string VerificationPrefix() const { return version_.AtLeast(3, 9) ? "TwoViewGeometry." : "SiftMatching."; }

 private:
  ColmapRunnerOptions options_;
  std::string binary_;
  ColmapVersion version_;
};

// The database layout a COLMAP version reads and writes natively.
DatabaseFormat DatabaseFormatForVersion(const ColmapVersion& version);
// That of the installed `colmap` (`binary`, empty: PATH); 3.8 when none runs.
DatabaseFormat DatabaseFormatOfInstalledColmap(const std::string& binary);

// Parses "COLMAP 3.8 -- Structure-from-Motion ..." (first line of `colmap -h`).
ColmapVersion ParseColmapVersion(const std::string& help_text);

// Key/value lines of `colmap model_analyzer` ("Registered images: 10").
std::map<std::string, double> ParseModelAnalyzerOutput(const std::string& text);

}  // namespace sceneglue
