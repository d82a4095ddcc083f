// Line-oriented lists: HLoc pair lists, query intrinsics lists, image lists.
// The first byte picks the reader, the rest is the file.
#include "features/image_list.h"
#include "fuzz/fuzz_input.h"
#include "pairs/pair_file.h"
#include "scene/intrinsics_list.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace sceneglue;
  if (size == 0) return 0;
  const std::string path = fuzz::WriteInput("list.txt", data + 1, size - 1);
  fuzz::ExpectOnlyErrors([&] {
    switch (data[0] % 3) {
      case 0: {
        PairCleanupStats stats;
        CleanPairs(ReadPairsFile(path), &stats);
        break;
      }
      case 1:
        for (const auto& [name, camera] : ReadIntrinsicsList(path)) camera.Check(name);
        break;
      default:
        ReadImageList(path);
    }
  });
  return 0;
}
