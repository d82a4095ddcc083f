// The features.h5 / matches.h5 readers, structure-aware: the input is decoded
// into HDF5 datasets (names, integer or float types, shapes, values incl.
// NaN/Inf and out-of-range indices) written through our H5File, then read
// back with FeatureFileReader and ReadPairMatches. Raw byte mutations of an
// HDF5 file would mostly test the HDF5 library's own parser instead.
#include <memory>
#include <string>
#include <vector>

#include <hdf5.h>

#include "features/feature_file.h"
#include "features/match_file.h"
#include "fuzz/fuzz_input.h"
#include "storage/h5_file.h"

namespace {

herr_t CollectName(hid_t, const char* name, const H5L_info_t*, void* names) {
  static_cast<std::vector<std::string>*>(names)->push_back(name);
  return 0;
}

void ClearRoot(hid_t file) {
  std::vector<std::string> names;
  hsize_t index = 0;
  H5Literate(file, H5_INDEX_NAME, H5_ITER_NATIVE, &index, CollectName, &names);
  for (const std::string& name : names) H5Ldelete(file, name.c_str(), H5P_DEFAULT);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace sceneglue;
  static const char* kGroups[] = {"a.png", "b.png", "a.png/b.png", "b.png/a.png", "a.png_b.png", ""};
  static const char* kNames[] = {"keypoints", "descriptors",      "scores",      "image_size",
                                 "matches0",  "matching_scores0", "visibility0", "visibility1"};
  constexpr int kMaxExtent = 12;
  fuzz::ByteStream in(data, size);
  // One in-memory file, emptied per input and recreated every kReuse inputs
  // (creating a file costs ~2 ms, on disk ~8 ms; emptying it far less).
  constexpr int kReuse = 1000;
  static std::unique_ptr<H5File> file_holder;
  static int uses = 0;
  if (!file_holder || ++uses % kReuse == 0) {
    file_holder.reset();  // HDF5 refuses to create a file of the name of one still open
    file_holder = std::make_unique<H5File>("fuzz.h5", H5Mode::kInMemory);
  }
  ClearRoot(file_holder->id());
  try {
    H5File& file = *file_holder;
    const int datasets = in.Byte() % 10;
    for (int d = 0; d < datasets && in.Remaining() > 0; ++d) {
      const std::string group = kGroups[in.Byte() % 6];
      const std::string name = kNames[in.Byte() % 8];
      const int kind = in.Byte() % 3;  // float32, int32, int64
      const int rank = 1 + in.Byte() % 3;
      std::vector<hsize_t> shape;
      size_t count = 1;
      for (int r = 0; r < rank; ++r) {
        shape.push_back(in.Byte() % (kMaxExtent + 1));
        count *= shape.back();
      }
      if (kind == 0) {
        std::vector<float> values(count);
        for (float& v : values) v = in.Float();
        file.WriteFloat(group, name, shape, values.data());
      } else if (kind == 1) {
        std::vector<int32_t> values(count);
        for (int32_t& v : values) v = static_cast<int32_t>(in.U32());
        file.WriteInt32(group, name, shape, values.data());
      } else {
        std::vector<int64_t> values(count);
        for (int64_t& v : values)
          v = static_cast<int64_t>(static_cast<int32_t>(in.U32())) * (in.Byte() % 3 ? 1 : 1 << 20);
        file.WriteInt64(group, name, shape, values.data());
      }
    }
  } catch (const Error&) {
    return 0;  // not a file our writer makes (e.g. a group name taken by a dataset)
  }
  const size_t fallback0 = in.Byte() % 16, fallback1 = in.Byte() % 16;
  const H5File& file = *file_holder;
  fuzz::ExpectOnlyErrors([&] {
    file.GroupsContaining(kFeatureMarker);
    size_t n[2] = {fallback0, fallback1};
    int k = 0;
    for (const char* image : {"a.png", "b.png"}) {
      if (file.Exists(std::string(image) + "/" + kFeatureMarker)) {
        const ImageFeatures f = ReadImageFeatures(file, image);
        if (f.keypoints.size() != 2 * f.Size() || f.descriptors.size() != f.Size() * f.descriptor_dim) __builtin_trap();
        n[k] = f.Size();
      }
      ++k;
    }
    if (const auto m = ReadPairMatches(file, "a.png", "b.png", n[0], n[1])) {
      if (m->matches0.size() != n[0]) __builtin_trap();
      for (int32_t j : m->matches0) {
        if (j < -1 || j >= static_cast<int64_t>(n[1])) __builtin_trap();  // the reader promises this
      }
    }
  });
  return 0;
}
