// The COLMAP database reader: the input is the SQLite file. Seeds are small
// databases of every layout we read (3.8, 3.10, 3.12, 4.x; write_seed_databases).
#include "colmap_bridge/database.h"
#include "fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace sceneglue;
  if (size == 0) return 0;  // an empty file is created as a new database: not a read
  const std::string path = fuzz::WriteInput("database.db", data, size);
  fuzz::ExpectOnlyErrors([&] {
    ColmapDatabase db(path);
    db.ReadCameras();
    for (const DatabaseImage& image : db.ReadImages()) {
      if (const auto keypoints = db.ReadKeypoints(image.image_id)) {
        if (keypoints->cols && keypoints->data.size() % keypoints->cols) __builtin_trap();
      }
      uint32_t cols = 0;
      if (const auto descriptors = db.ReadDescriptors(image.image_id, &cols)) {
        if (cols && descriptors->size() % cols) __builtin_trap();
      }
      db.ReadDescriptorType(image.image_id);
    }
    db.ImagesWithoutFrames();
    for (const ImagePairId pair : db.ReadMatchPairIds()) {
      const auto [id1, id2] = ImageIdsFromPairId(pair);
      db.ReadMatches(id1, id2);
    }
    for (const ImagePairId pair : db.ReadTwoViewGeometryPairIds()) {
      const auto [id1, id2] = ImageIdsFromPairId(pair);
      db.ReadTwoViewGeometry(id1, id2);
    }
  });
  return 0;
}
