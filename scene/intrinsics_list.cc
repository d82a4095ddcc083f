#include "scene/intrinsics_list.h"

#include <fstream>
#include <iomanip>
#include <sstream>

#include "util/error.h"
#include "util/file_utils.h"
#include "util/text_lines.h"

namespace sceneglue {

std::map<std::string, Camera> ReadIntrinsicsList(const std::string& path) {
  std::map<std::string, Camera> cameras;
  ForEachDataLine(path, "intrinsics list", [&](const std::string& line, size_t number) {
    const std::string where = path + ":" + std::to_string(number);
    std::istringstream in(line);
    std::string name, model;
    Camera camera;
    SG_CHECK(in >> name >> model >> camera.width >> camera.height, where,
             ": expected 'name MODEL WIDTH HEIGHT params...'");
    try {
      camera.model_id = CameraModelByName(model).id;
    } catch (const Error& e) {
      SG_THROW(where, ": ", e.what());
    }
    std::string token;
    while (in >> token) {
      const std::optional<double> value = ParseFiniteDouble(token);
      SG_CHECK(value.has_value(), where, ": camera parameter '", token, "' is not a finite number");
      camera.params.push_back(*value);
    }
    camera.prior_focal_length = true;
    camera.Check(where);
    SG_CHECK(cameras.emplace(name, camera).second, where, ": image ", name, " listed twice");
  });
  return cameras;
}

std::map<std::string, Camera> ReadIntrinsicsLists(const std::vector<std::string>& paths) {
  std::map<std::string, Camera> all;
  for (const std::string& path : paths) {
    for (auto& [name, camera] : ReadIntrinsicsList(path)) {
      SG_CHECK(all.emplace(name, camera).second, path, ": image ", name, " is also in an earlier intrinsics list");
    }
  }
  return all;
}

void WriteIntrinsicsList(const std::string& path, const std::map<std::string, Camera>& cameras) {
  std::ostringstream out;
  out << std::setprecision(17);
  for (const auto& [name, camera] : cameras) {
    out << name << " " << camera.Model().name << " " << camera.width << " " << camera.height;
    for (double p : camera.params) out << " " << p;
    out << "\n";
  }
  const std::string text = out.str();
  WriteTextFileAtomically(path, text);
}

}  // namespace sceneglue
