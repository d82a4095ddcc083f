// Writes the seed corpus of fuzz_colmap_database: one small database per
// layout (2 cameras, 3 images, keypoints, descriptors, matches, two-view
// geometries), made by our writer. Usage: write_seed_databases OUT_DIR
#include <filesystem>
#include <iostream>

#include <sqlite3.h>

#include "colmap_bridge/database.h"
#include "scene/camera_models.h"

int main(int argc, char** argv) {
  using namespace sceneglue;
  if (argc != 2) {
    std::cerr << "usage: write_seed_databases OUT_DIR\n";
    return 1;
  }
  std::filesystem::create_directories(argv[1]);
  for (const char* version : {"3.8", "3.10", "3.12", "4"}) {
    const std::string path = std::string(argv[1]) + "/seed_" + version + ".db";
    std::filesystem::remove(path);
    ColmapDatabase db(path, DatabaseFormatForColmapVersion(version));
    Camera camera;
    camera.model_id = CameraModelByName("SIMPLE_RADIAL").id;
    camera.width = 64;
    camera.height = 48;
    camera.params = {60, 32, 24, 0.01};
    const uint32_t c1 = db.AddCamera(camera);
    camera.model_id = CameraModelByName("PINHOLE").id;
    camera.params = {60, 61, 32, 24};
    const uint32_t c2 = db.AddCamera(camera);
    uint32_t ids[3];
    for (int i = 0; i < 3; ++i) {
      ids[i] = db.AddImage("dir/image" + std::to_string(i) + ".jpg", i == 2 ? c2 : c1);
      KeypointBlob keypoints;
      keypoints.cols = 6;
      for (int k = 0; k < 5; ++k) {
        for (float v : {1.5f * k + i, 2.0f * k, 1.f, 0.f, 0.f, 1.f}) keypoints.data.push_back(v);
      }
      db.WriteKeypoints(ids[i], keypoints);
    }
    db.WriteMatches(ids[0], ids[1], {{0, 1}, {2, 2}, {4, 3}});
    db.WriteMatches(ids[1], ids[2], {{1, 0}});
    TwoViewGeometry geometry;
    geometry.config = TwoViewConfig::kCalibrated;
    geometry.inlier_matches = {{0, 1}, {2, 2}};
    db.WriteTwoViewGeometry(ids[0], ids[1], geometry);
    // Descriptors through SQLite (our writer never writes COLMAP's SIFT rows);
    // 4.x has a descriptor type column (0: SIFT).
    sqlite3* raw = nullptr;
    sqlite3_open(path.c_str(), &raw);
    const std::string blob(5 * 128, 'x');
    for (int i = 0; i < 3; ++i) {
      const std::string sql = std::string("INSERT INTO descriptors VALUES (") + std::to_string(ids[i]) +
                              (std::string(version) == "4" ? ", 0" : "") + ", 5, 128, zeroblob(640));";
      sqlite3_exec(raw, sql.c_str(), nullptr, nullptr, nullptr);
    }
    // Small pages keep the seeds (and the fuzzer's inputs) small.
    sqlite3_exec(raw, "PRAGMA page_size = 512; VACUUM;", nullptr, nullptr, nullptr);
    sqlite3_close(raw);
    std::cout << path << "\n";
  }
  return 0;
}
