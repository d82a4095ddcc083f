// Writes a features.h5 with random keypoints and unit RootSIFT-like
// descriptors for every image name of the given pair files, so pipelines can
// be timed at the scale of real benchmark lists (e.g. Aachen's 131k pairs)
// without the images. Random descriptors make nn matching sparse but real.
//   bench_synthetic_features --keypoints 64 --out F.h5 PAIRS.txt [PAIRS.txt ...]
#include <cmath>
#include <iostream>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "features/feature_file.h"
#include "features/random_features.h"
#include "pairs/pair_file.h"
#include "storage/h5_file.h"
#include "util/error.h"

int main(int argc, char** argv) {
  using namespace sceneglue;
  try {
    int keypoints = 64;
    std::string out;
    std::vector<std::string> lists;
    for (int i = 1; i < argc; ++i) {
      const std::string arg = argv[i];
      if (arg == "--keypoints" && i + 1 < argc)
        keypoints = std::stoi(argv[++i]);
      else if (arg == "--out" && i + 1 < argc)
        out = argv[++i];
      else
        lists.push_back(arg);
    }
    SG_CHECK(!out.empty() && !lists.empty() && keypoints > 0,
             "usage: bench_synthetic_features --keypoints K --out F.h5 PAIRS...");
    std::set<std::string> names;
    for (const std::string& list : lists) {
      for (const auto& [a, b] : ReadPairsFile(list)) {
        names.insert(a);
        names.insert(b);
      }
    }
    constexpr int kWidth = 1024, kHeight = 768, kDim = 128;
    std::mt19937_64 rng(7);
    H5File file(out, H5Mode::kCreate);
    for (const std::string& name : names) {
      const ImageFeatures f = RandomImageFeatures(keypoints, kWidth, kHeight, kDim, rng);
      WriteImageFeatures(file, name, f, {{"extractor", "synthetic"}, {"options", "{}"}});
    }
    std::cout << names.size() << " images with " << keypoints << " keypoints each in " << out << "\n";
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
