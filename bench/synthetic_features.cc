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
      if (arg == "--keypoints" && i + 1 < argc) keypoints = std::stoi(argv[++i]);
      else if (arg == "--out" && i + 1 < argc) out = argv[++i];
      else lists.push_back(arg);
    }
    SG_CHECK(!out.empty() && !lists.empty() && keypoints > 0, "usage: bench_synthetic_features --keypoints K --out F.h5 PAIRS...");
    std::set<std::string> names;
    for (const std::string& list : lists) {
      for (const auto& [a, b] : ReadPairsFile(list)) {
        names.insert(a);
        names.insert(b);
      }
    }
    constexpr int kWidth = 1024, kHeight = 768, kDim = 128;
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<float> x(0.f, kWidth - 1.f), y(0.f, kHeight - 1.f), unit(0.f, 1.f);
    H5File file(out, H5Mode::kCreate);
    for (const std::string& name : names) {
      ImageFeatures f;
      f.width = kWidth;
      f.height = kHeight;
      f.descriptor_dim = kDim;
      for (int k = 0; k < keypoints; ++k) {
        f.keypoints.push_back(x(rng));
        f.keypoints.push_back(y(rng));
        f.scores.push_back(unit(rng));
        double norm = 0;
        std::vector<float> d(kDim);
        for (float& v : d) norm += (v = unit(rng)) * v;
        for (float& v : d) f.descriptors.push_back(static_cast<float>(v / std::sqrt(norm)));
      }
      WriteImageFeatures(file, name, f, {{"extractor", "synthetic"}, {"options", "{}"}});
    }
    std::cout << names.size() << " images with " << keypoints << " keypoints each in " << out << "\n";
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
