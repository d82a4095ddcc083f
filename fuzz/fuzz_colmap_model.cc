// COLMAP model readers (binary and text, 3.8 and 3.12+ with rigs/frames).
// The first byte picks the file the rest becomes and the format; the other
// files of the model are valid and empty, so the fuzzed one is reached.
#include <filesystem>

#include "fuzz/fuzz_input.h"
#include "scene/model_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace sceneglue;
  namespace fs = std::filesystem;
  if (size == 0) return 0;
  static const char* kFiles[] = {"cameras", "images", "points3D", "rigs", "frames"};
  const int file = data[0] % 5;
  const bool text = (data[0] / 5) % 2;
  const bool with_rigs = file >= 3 || (data[0] / 10) % 2;
  const fs::path dir = fuzz::ScratchDir() / "model";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const uint8_t zero_count[8] = {0};
  for (int f = 0; f < (with_rigs ? 5 : 3); ++f) {
    const std::string name = std::string(kFiles[f]) + (text ? ".txt" : ".bin");
    if (f == file) {
      std::ofstream(dir / name, std::ios::binary).write(reinterpret_cast<const char*>(data + 1), size - 1);
    } else if (text) {
      std::ofstream(dir / name) << "# empty\n";
    } else {
      std::ofstream(dir / name, std::ios::binary).write(reinterpret_cast<const char*>(zero_count), 8);
    }
  }
  fuzz::ExpectOnlyErrors([&] { ReadModel(dir.string()).Check("fuzz model"); });
  return 0;
}
