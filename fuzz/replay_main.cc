// Runs a fuzz target without libFuzzer (the normal gcc build): every file
// under the given folders, then `--mutations N` seeded variants of them (bit
// flips, special bytes, truncations, repeated and inserted chunks). A crash
// or an exception other than sceneglue::Error fails the CTest smoke run.
#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <random>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);

namespace {

std::vector<uint8_t> Mutate(std::vector<uint8_t> bytes, std::mt19937_64& rng) {
  const int edits = 1 + static_cast<int>(rng() % 4);
  for (int e = 0; e < edits; ++e) {
    const size_t n = bytes.size();
    const size_t at = n ? rng() % n : 0;
    switch (rng() % 5) {
      case 0:
        if (n) bytes[at] ^= static_cast<uint8_t>(1u << (rng() % 8));
        break;
      case 1: {
        static const uint8_t kSpecial[] = {0x00, 0xff, 0x7f, 0x80, 0x01, 0xfe};
        if (n) bytes[at] = kSpecial[rng() % sizeof(kSpecial)];
        break;
      }
      case 2:
        bytes.resize(at);
        break;
      case 3: {
        const size_t length = std::min<size_t>(n - at, 1 + rng() % 64);
        const std::vector<uint8_t> chunk(bytes.begin() + at, bytes.begin() + at + length);
        bytes.insert(bytes.begin() + at, chunk.begin(), chunk.end());
        break;
      }
      default: {
        std::vector<uint8_t> random(1 + rng() % 16);
        for (uint8_t& b : random) b = static_cast<uint8_t>(rng());
        bytes.insert(bytes.begin() + at, random.begin(), random.end());
      }
    }
  }
  return bytes;
}

}  // namespace

int main(int argc, char** argv) {
  long mutations = 0;
  std::vector<std::filesystem::path> files;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--mutations" && i + 1 < argc) {
      mutations = std::stol(argv[++i]);
    } else if (std::filesystem::is_directory(arg)) {
      for (const auto& entry : std::filesystem::recursive_directory_iterator(arg)) {
        if (entry.is_regular_file()) files.push_back(entry.path());
      }
    } else {
      files.emplace_back(arg);
    }
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) {
    std::cerr << "usage: " << argv[0] << " [--mutations N] CORPUS_DIR_OR_FILE...: no input files found\n";
    return 1;
  }
  std::vector<std::vector<uint8_t>> inputs;
  for (const auto& path : files) {
    std::ifstream in(path, std::ios::binary);
    inputs.emplace_back(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    LLVMFuzzerTestOneInput(inputs.back().data(), inputs.back().size());
  }
  std::mt19937_64 rng(1);
  for (long m = 0; m < mutations; ++m) {
    const std::vector<uint8_t> input = Mutate(inputs[rng() % inputs.size()], rng);
    LLVMFuzzerTestOneInput(input.data(), input.size());
  }
  std::cout << files.size() << " corpus inputs and " << mutations << " mutations ran without a crash\n";
  return 0;
}
