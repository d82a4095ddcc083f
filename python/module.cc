// The `sceneglue` Python module (pybind11): arrays in, arrays out for the
// extractor and the matchers (the same code paths as `sceneglue extract` and
// `sceneglue match`), and the pipeline steps with keyword arguments named
// after the CLI flags (`--max-keypoints` -> max_keypoints). The GIL is
// released while C++ computes; sceneglue::Error becomes RuntimeError with the
// CLI's message.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <opencv2/imgproc.hpp>

#include <memory>
#include <string>

#include "features/feature_extractor.h"
#include "features/sift_extractor.h"
#include "geometry/rigid3d.h"
#include "matcher/nn_matcher.h"
#include "pipelines/colmap_match.h"
#include "pipelines/extract.h"
#include "pipelines/import.h"
#include "pipelines/localize.h"
#include "pipelines/match.h"
#include "pipelines/merge.h"
#include "pipelines/option_tables.h"
#include "pipelines/pairs.h"
#include "pipelines/refine.h"
#include "pipelines/report.h"
#include "pipelines/sfm.h"
#include "pipelines/triangulate.h"
#include "python/option_kwargs.h"
#include "sceneglue/version.h"
#include "util/error.h"
#include "util/progress.h"

namespace py = pybind11;

namespace sceneglue {
namespace {

using FloatArray = py::array_t<float, py::array::c_style | py::array::forcecast>;

std::string ShapeOf(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

[[noreturn]] void ShapeError(const std::string& what, const std::string& expected, const py::array& given) {
  throw py::value_error(what + ": expected shape " + expected + ", got " + ShapeOf(given) + " of dtype " +
                        std::string(py::str(given.dtype())));
}

// An HxW or HxWx3 (RGB) uint8 array, or a path, as 8-bit gray.
cv::Mat GrayImage(const py::object& image) {
  if (py::isinstance<py::str>(image)) return ReadGrayImage(image.cast<std::string>());
  const py::array a = py::array::ensure(image);
  if (!a || a.dtype().kind() != 'u' || a.itemsize() != 1 || (a.ndim() != 2 && !(a.ndim() == 3 && a.shape(2) == 3))) {
    ShapeError("image", "(H, W) or (H, W, 3) uint8 (RGB), or a path", a);
  }
  const auto c = py::array_t<uint8_t, py::array::c_style | py::array::forcecast>::ensure(a);
  const int h = static_cast<int>(c.shape(0)), w = static_cast<int>(c.shape(1));
  cv::Mat view(h, w, a.ndim() == 2 ? CV_8UC1 : CV_8UC3, const_cast<uint8_t*>(c.data()));
  cv::Mat gray;
  if (a.ndim() == 2)
    gray = view.clone();
  else
    cv::cvtColor(view, gray, cv::COLOR_RGB2GRAY);
  return gray;
}

py::dict FeaturesToDict(const ImageFeatures& f) {
  const py::ssize_t n = static_cast<py::ssize_t>(f.Size()), d = f.descriptor_dim;
  FloatArray keypoints({n, py::ssize_t{2}});
  std::copy(f.keypoints.begin(), f.keypoints.end(), keypoints.mutable_data());
  FloatArray descriptors({d, n});  // [D x N], as HLoc stores them
  float* out = descriptors.mutable_data();
  for (py::ssize_t i = 0; i < n; ++i) {
    for (py::ssize_t c = 0; c < d; ++c) out[c * n + i] = f.descriptors[i * d + c];
  }
  py::dict r;
  r["keypoints"] = keypoints;
  r["descriptors"] = descriptors;
  r["scores"] = FloatArray(n, f.scores.data());
  if (!f.scales.empty()) r["scales"] = FloatArray(n, f.scales.data());
  if (!f.orientations.empty()) r["orientations"] = FloatArray(n, f.orientations.data());
  const int64_t size[2] = {f.width, f.height};
  r["image_size"] = py::array_t<int64_t>(2, size);
  return r;
}

// HLoc's per-image dict (keypoints [N x 2], descriptors [D x N], scores [N],
// image_size [2] = (W, H); scales / orientations optional) -> ImageFeatures.
ImageFeatures DictToFeatures(const py::dict& d, const std::string& which) {
  for (const char* key : {"keypoints", "descriptors"}) {
    if (!d.contains(key)) throw py::key_error(which + ": missing '" + key + "'");
  }
  const FloatArray kp = FloatArray::ensure(d["keypoints"]);
  if (!kp || kp.ndim() != 2 || kp.shape(1) != 2)
    ShapeError(which + "['keypoints']", "(N, 2)", py::array(d["keypoints"]));
  const py::ssize_t n = kp.shape(0);
  const FloatArray desc = FloatArray::ensure(d["descriptors"]);
  if (!desc || desc.ndim() != 2 || desc.shape(1) != n) {
    ShapeError(which + "['descriptors']", "(D, " + std::to_string(n) + ")", py::array(d["descriptors"]));
  }
  ImageFeatures f;
  f.descriptor_dim = static_cast<int>(desc.shape(0));
  f.keypoints.assign(kp.data(), kp.data() + 2 * n);
  f.descriptors.resize(static_cast<size_t>(n * f.descriptor_dim));
  for (py::ssize_t i = 0; i < n; ++i) {
    for (py::ssize_t c = 0; c < f.descriptor_dim; ++c) f.descriptors[i * f.descriptor_dim + c] = desc.data()[c * n + i];
  }
  auto vector_of = [&](const char* key, std::vector<float>* out, bool required) {
    if (!d.contains(key)) {
      if (required) out->assign(static_cast<size_t>(n), 1.0f);
      return;
    }
    const FloatArray a = FloatArray::ensure(d[key]);
    if (!a || a.ndim() != 1 || a.shape(0) != n)
      ShapeError(which + "['" + key + "']", "(" + std::to_string(n) + ",)", py::array(d[key]));
    out->assign(a.data(), a.data() + n);
  };
  vector_of("scores", &f.scores, true);
  vector_of("scales", &f.scales, false);
  vector_of("orientations", &f.orientations, false);
  if (d.contains("image_size")) {
    const auto size = py::array_t<int64_t, py::array::forcecast>::ensure(d["image_size"]);
    if (!size || size.size() != 2) ShapeError(which + "['image_size']", "(2,) = (W, H)", py::array(d["image_size"]));
    f.width = static_cast<int>(size.data()[0]);
    f.height = static_cast<int>(size.data()[1]);
  }
  f.Check(which);
  return f;
}

py::dict MatchesToDict(const PairMatches& m) {
  py::dict r;
  r["matches0"] = py::array_t<int32_t>(static_cast<py::ssize_t>(m.matches0.size()), m.matches0.data());
  r["matching_scores0"] = FloatArray(static_cast<py::ssize_t>(m.scores0.size()), m.scores0.data());
  return r;
}

// A pair matcher built once (weights loaded once), called for many pairs.
class PyMatcher {
 public:
  explicit PyMatcher(const MatchOptions& options) : options_(options) {
    options_.pairs = options_.features = options_.out = "-";  // Check() wants them; unused here
    options_.Check();
    match_ = MakePairMatcher(options_);
  }
  py::dict Match(const py::dict& feats0, const py::dict& feats1) const {
    const ImageFeatures f0 = DictToFeatures(feats0, "feats0"), f1 = DictToFeatures(feats1, "feats1");
    PairMatches m;
    {
      py::gil_scoped_release release;
      m = match_(f0, f1);
    }
    return MatchesToDict(m);
  }

 private:
  MatchOptions options_;
  PairMatcher match_;
};

py::tuple PoseTuple(const Rigid3d& cam_from_world) {
  const auto q = QuaternionToWxyz(cam_from_world.rotation);
  const Eigen::Vector3d& t = cam_from_world.translation;
  return py::make_tuple(py::make_tuple(q[0], q[1], q[2], q[3]), py::make_tuple(t.x(), t.y(), t.z()));
}

// Runs a pipeline step without the GIL; the summary is built with it.
template <typename Options, typename Step, typename ToDict>
py::dict RunStep(const char* name, const OptionTable<Options>& table, const py::kwargs& kwargs, Step step,
                 ToDict to_dict) {
  const Options o = FromKwargs(name, table, kwargs);
  decltype(step(o)) result;
  {
    py::gil_scoped_release release;
    result = step(o);
  }
  return to_dict(result);
}

}  // namespace
}  // namespace sceneglue

PYBIND11_MODULE(_sceneglue, m) {
  using namespace sceneglue;
  m.doc() = "SceneGlue-C++: SIFT extraction, SceneGlue / nearest-neighbour matching and the pipeline steps";
  m.attr("__version__") = SCENEGLUE_VERSION;
  py::register_exception<Error>(m, "Error", PyExc_RuntimeError);

  m.def(
      "extract",
      [](const py::object& image, const std::string& conf, int max_keypoints, int resize_max) {
        ExtractOptions o;
        o.images = o.out = "-";
        o.conf = ParseExtractorConf(conf);
        o.max_keypoints = max_keypoints;
        o.resize_max = resize_max;
        o.Check();
        const cv::Mat gray = GrayImage(image);
        const std::unique_ptr<FeatureExtractor> extractor = MakeExtractor(o);
        ImageFeatures f;
        {
          py::gil_scoped_release release;
          f = extractor->Extract(gray);
        }
        return FeaturesToDict(f);
      },
      py::arg("image"), py::arg("conf") = "sift", py::arg("max_keypoints") = 4096, py::arg("resize_max") = -1,
      "Keypoints of a path or an (H, W) / (H, W, 3) RGB uint8 array, as `sceneglue extract` computes them:\n"
      "dict(keypoints [N x 2] float32, descriptors [D x N], scores [N], scales, orientations, image_size (W, H)).");

  py::class_<PyMatcher>(m, "Matcher", "SceneGlue (or nn) matching with `sceneglue match`'s options")
      .def(py::init([](const py::kwargs& kwargs) {
             return std::make_unique<PyMatcher>(FromKwargs("Matcher", MatcherOptionTable(), kwargs));
           }),
           "Matcher(weights=None, precision='auto', threads=0, match_threshold=-1, keypoint_budget=0, "
           "prune_visibility=0, engine='fast', matcher='sceneglue', ...): the flags of `sceneglue match`")
      .def("match", &PyMatcher::Match, py::arg("feats0"), py::arg("feats1"),
           "dict(matches0 [N0] int32 (-1 unmatched), matching_scores0 [N0] float32), as `sceneglue match` writes");

  m.def(
      "match_nn",
      [](const py::dict& feats0, const py::dict& feats1, double ratio, bool mutual, double distance) {
        NearestNeighborOptions o;
        o.ratio_threshold = ratio;
        o.mutual_check = mutual;
        o.distance_threshold = distance;
        o.Check();
        const ImageFeatures f0 = DictToFeatures(feats0, "feats0"), f1 = DictToFeatures(feats1, "feats1");
        PairMatches r;
        {
          py::gil_scoped_release release;
          r = MatchNearestNeighbor(f0, f1, o);
        }
        return MatchesToDict(r);
      },
      py::arg("feats0"), py::arg("feats1"), py::arg("ratio") = 0.8, py::arg("mutual") = true, py::arg("distance") = 0.0,
      "Mutual nearest neighbours with the ratio test (`match --matcher nn`)");

  m.def(
      "extract_folder",
      [](const py::kwargs& kwargs) {
        const ExtractOptions o = FromKwargs("extract_folder", ExtractOptionTable(), kwargs);
        py::gil_scoped_release release;
        const ExtractSummary s = RunExtract(o);
        py::gil_scoped_acquire acquire;
        return py::dict(py::arg("images_in_output") = s.images_in_output,
                        py::arg("images_extracted") = s.images_extracted, py::arg("seconds") = s.seconds);
      },
      "`sceneglue extract` (images=, out=, conf=, max_keypoints=, resize_max=, ...)");
  m.def(
      "match_pairs",
      [](const py::kwargs& kwargs) {
        const MatchOptions o = FromKwargs("match_pairs", MatchOptionTable(), kwargs);
        py::gil_scoped_release release;
        const MatchSummary s = RunMatch(o);
        py::gil_scoped_acquire acquire;
        return py::dict(py::arg("pairs_in_output") = s.pairs_in_output, py::arg("pairs_matched") = s.pairs_matched,
                        py::arg("matches") = s.matches, py::arg("seconds") = s.seconds);
      },
      "`sceneglue match` (pairs=, features=, out=, matcher=, weights=, ...)");
  m.def(
      "refine",
      [](const py::kwargs& kwargs) {
        const RefineOptions o = FromKwargs("refine", RefineOptionTable(), kwargs);
        py::gil_scoped_release release;
        const RefineSummary s = RunRefine(o);
        py::gil_scoped_acquire acquire;
        return py::dict(py::arg("images") = s.num_images, py::arg("tracks") = s.tracks.num_tracks,
                        py::arg("moved") = s.refinement.num_moved,
                        py::arg("median_shift_px") = s.refinement.median_shift_px, py::arg("seconds") = s.seconds);
      },
      "`sceneglue refine` (features=, matches=, images=, out=, pairs=, max_shift=, ...)");
  m.def(
      "localize",
      [](const py::kwargs& kwargs) {
        return RunStep("localize", LocalizeOptionTable(), kwargs, RunLocalize, [](const LocalizeSummary& s) {
          py::dict poses;
          for (const auto& [name, pose] : s.localized_poses) poses[py::str(name)] = PoseTuple(pose);
          return py::dict(py::arg("queries") = s.queries, py::arg("localized") = s.localized,
                          py::arg("fallbacks") = s.fallbacks, py::arg("skipped") = s.skipped, py::arg("poses") = poses);
        });
      },
      "`sceneglue localize` (reference=, queries=, pairs=, features=, matches=, out=, ...); poses: name -> "
      "((qw, qx, qy, qz), (tx, ty, tz)) cam_from_world");
  m.def(
      "triangulate",
      [](const py::kwargs& kwargs) {
        return RunStep(
            "triangulate", TriangulateOptionTable(), kwargs, RunTriangulate, [](const TriangulateSummary& s) {
              return py::dict(
                  py::arg("model_dir") = s.model_dir, py::arg("registered_images") = s.model.num_registered_images,
                  py::arg("points3D") = s.model.num_points3D, py::arg("mean_track_length") = s.model.mean_track_length,
                  py::arg("mean_reprojection_error") = s.model.mean_reprojection_error);
            });
      },
      "`sceneglue triangulate` (reference=, images=, pairs=, features=, matches=, out=, verification=, ...)");
  m.def(
      "pairs",
      [](const py::kwargs& kwargs) {
        return RunStep("pairs", PairsOptionTable(), kwargs, RunPairs, [](const std::vector<ImagePair>& pairs) {
          py::list list;
          for (const auto& [a, b] : pairs) list.append(py::make_tuple(a, b));
          return py::dict(py::arg("pairs") = list);
        });
      },
      "`sceneglue pairs METHOD` (method='exhaustive' | 'sequential' | 'retrieval' | 'covisibility' | 'poses', "
      "images=, out=, num_matched=, ...); pairs: [(name0, name1)]");
  m.def(
      "merge",
      [](const py::kwargs& kwargs) {
        return RunStep(
            "merge", MergeOptionTable(), kwargs,
            [](const MergeOptions& o) {
              RunMerge(o);
              return o.out;
            },
            [](const std::string& out) { return py::dict(py::arg("out") = out); });
      },
      "`sceneglue merge` (out=, workers=, pairs= or images=): the workers' segments into one file");
  m.def(
      "import_",
      [](const py::kwargs& kwargs) {
        return RunStep("import_", ImportOptionTable(), kwargs, RunImport, [](const ImportSummary& s) {
          return py::dict(py::arg("images_added") = s.images_added, py::arg("cameras_added") = s.cameras_added,
                          py::arg("pairs_written") = s.pairs_written, py::arg("matches_written") = s.matches_written);
        });
      },
      "`sceneglue import` (database=, features=, matches=, pairs=, camera_mode=, ...): features and matches into a "
      "COLMAP database");
  m.def(
      "colmap_match",
      [](const py::kwargs& kwargs) {
        return RunStep("colmap_match", ColmapMatchOptionTable(), kwargs, RunColmapMatch,
                       [](const ColmapMatchSummary& s) {
                         return py::dict(py::arg("pairs") = s.pairs, py::arg("pairs_matched") = s.pairs_matched,
                                         py::arg("matches") = s.matches, py::arg("verified") = s.verified);
                       });
      },
      "`sceneglue colmap-match` (database_path=, exhaustive=True | sequential=True | match_list=, matcher=, "
      "weights=, keypoint_budget=, ...)");
  m.def(
      "report",
      [](const py::kwargs& kwargs) {
        return RunStep("report", ReportOptionTable(), kwargs, RunReport, [](const ReportSummary& s) {
          return py::dict(py::arg("path") = s.path, py::arg("bytes") = s.bytes, py::arg("images") = s.images,
                          py::arg("points_total") = s.points_total, py::arg("points_shown") = s.points_shown,
                          py::arg("queries") = s.queries, py::arg("seconds") = s.seconds);
        });
      },
      "`sceneglue report` (workspace= | database=, model=, images= | poses=, reference=, ...): the HTML page");
  m.def(
      "_set_progress_sink",
      [](const py::object& callback) {
        if (callback.is_none()) {
          SetProgressSink(nullptr);
          return;
        }
        // Called from C++ threads while the GIL is released by the step.
        auto keep = std::make_shared<py::object>(callback);
        SetProgressSink([keep](const ProgressUpdate& u) {
          py::gil_scoped_acquire acquire;
          try {
            (*keep)(py::dict(py::arg("label") = u.label, py::arg("unit") = u.unit, py::arg("done") = u.done,
                             py::arg("total") = u.total, py::arg("elapsed_seconds") = u.elapsed_seconds,
                             py::arg("rate") = u.rate, py::arg("eta_seconds") = u.eta_seconds,
                             py::arg("final") = u.final, py::arg("message") = u.Message()));
          } catch (py::error_already_set& e) {
            e.discard_as_unraisable("sceneglue progress callback");
          }
        });
      },
      py::arg("callback"), "Progress lines go to callback(dict) (None: stderr); see sceneglue.set_progress");
  m.def(
      "sfm",
      [](const py::kwargs& kwargs) {
        const SfmOptions o = FromKwargs("sfm", SfmOptionTable(), kwargs);
        py::gil_scoped_release release;
        const SfmResult r = RunSfm(o);
        py::gil_scoped_acquire acquire;
        return py::dict(py::arg("best_model_dir") = r.best_model_dir, py::arg("num_images") = r.num_images,
                        py::arg("registered_images") = r.best.num_registered_images,
                        py::arg("points3D") = r.best.num_points3D,
                        py::arg("mean_track_length") = r.best.mean_track_length,
                        py::arg("mean_reprojection_error") = r.best.mean_reprojection_error,
                        py::arg("num_models") = r.num_models, py::arg("seconds") = r.seconds);
      },
      "`sceneglue sfm` (images=, out=, matcher=, max_keypoints=, refine=, ...)");
}
