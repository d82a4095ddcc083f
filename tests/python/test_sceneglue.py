"""The `sceneglue` Python package against the `sceneglue` CLI on the same inputs.

Run by CTest (label `python`) with PYTHONPATH set to the build's package and SCENEGLUE_CLI to the
executable; the images are textures written here, the features and matches come from both sides.
"""
import json
import os
import shutil
import subprocess
import sqlite3
import struct
import threading

import h5py
import numpy as np
import pytest

import sceneglue

CLI = os.environ.get("SCENEGLUE_CLI", "sceneglue")


def write_pgm(path, image):
    h, w = image.shape
    with open(path, "wb") as f:
        f.write(b"P5\n%d %d\n255\n" % (w, h))
        f.write(image.astype(np.uint8).tobytes())


def texture(seed, h=360, w=480):
    """Blobs and edges at several scales: plenty of SIFT keypoints."""
    rng = np.random.default_rng(seed)
    y, x = np.mgrid[0:h, 0:w].astype(np.float64)
    image = np.full((h, w), 128.0)
    for _ in range(160):
        cx, cy, r = rng.uniform(0, w), rng.uniform(0, h), rng.uniform(3, 25)
        image += rng.uniform(-90, 90) * np.exp(-((x - cx) ** 2 + (y - cy) ** 2) / (2 * r * r))
    return np.clip(image, 0, 255).astype(np.uint8)


def run(*args):
    result = subprocess.run([CLI, *map(str, args)], capture_output=True, text=True)
    assert result.returncode == 0, result.stdout + result.stderr
    return result


def read_features(path, name):
    with h5py.File(path, "r") as f:
        g = f[name]
        feats = {k: g[k][()] for k in g.keys()}
    feats["keypoints"] = feats["keypoints"].astype(np.float32)
    feats["descriptors"] = feats["descriptors"].astype(np.float32)
    return feats


def read_matches(path, name0, name1):
    with h5py.File(path, "r") as f:
        g = f[name0][name1]
        return g["matches0"][()], g["matching_scores0"][()]


def read_registered_count_and_points(model_dir):
    """(registered images, 3D points) of a binary COLMAP model."""
    with open(os.path.join(str(model_dir), "images.bin"), "rb") as f:
        (images,) = struct.unpack("<Q", f.read(8))
    with open(os.path.join(str(model_dir), "points3D.bin"), "rb") as f:
        (points,) = struct.unpack("<Q", f.read(8))
    return images, points


@pytest.fixture(scope="module")
def scene(tmp_path_factory):
    """Two views of one texture (the second shifted and cropped), their CLI features and matches."""
    d = tmp_path_factory.mktemp("scene")
    images = d / "images"
    images.mkdir()
    base = texture(1, 400, 520)
    write_pgm(images / "a.pgm", base[10:370, 10:490])
    write_pgm(images / "b.pgm", base[30:390, 25:505])
    (d / "pairs.txt").write_text("a.pgm b.pgm\n")
    run("extract", "--images", images, "--max-keypoints", 512, "--out", d / "features.h5")
    run("match", "--pairs", d / "pairs.txt", "--features", d / "features.h5", "--threads", 2,
        "--out", d / "matches_sceneglue.h5")
    run("match", "--pairs", d / "pairs.txt", "--features", d / "features.h5", "--matcher", "nn", "--ratio", 0.8,
        "--out", d / "matches_nn.h5")
    return d


def test_extract_equals_the_cli_for_a_path_and_an_array(scene):
    cli = read_features(scene / "features.h5", "a.pgm")
    from_path = sceneglue.extract(str(scene / "images" / "a.pgm"), max_keypoints=512)
    np.testing.assert_array_equal(from_path["keypoints"], cli["keypoints"])
    np.testing.assert_array_equal(from_path["descriptors"], cli["descriptors"])
    np.testing.assert_array_equal(from_path["scores"], cli["scores"].astype(np.float32))
    assert from_path["keypoints"].shape == (cli["keypoints"].shape[0], 2)
    assert from_path["descriptors"].shape[0] == 128
    assert list(from_path["image_size"]) == [480, 360]
    gray = texture(1, 400, 520)[10:370, 10:490]
    from_array = sceneglue.extract(gray, max_keypoints=512)
    np.testing.assert_array_equal(from_array["keypoints"], cli["keypoints"])
    rgb = np.repeat(gray[:, :, None], 3, axis=2)
    np.testing.assert_array_equal(sceneglue.extract(rgb, max_keypoints=512)["keypoints"], cli["keypoints"])


def test_matcher_returns_what_sceneglue_match_writes(scene):
    f0 = read_features(scene / "features.h5", "a.pgm")
    f1 = read_features(scene / "features.h5", "b.pgm")
    matches0, scores0 = read_matches(scene / "matches_sceneglue.h5", "a.pgm", "b.pgm")
    out = sceneglue.Matcher(threads=2).match(f0, f1)
    np.testing.assert_array_equal(out["matches0"], matches0)
    np.testing.assert_array_equal(out["matching_scores0"], scores0.astype(np.float32))
    assert (out["matches0"] >= 0).sum() > 50, "the two crops overlap"


SHARED = os.environ.get("SCENEGLUE_SHARED",
                        os.path.join(os.environ.get("SCENEGLUE_SOURCE_DIR", os.getcwd()), "..", "shared"))


def read_safetensors(path):
    """name -> numpy array of a safetensors file (F32 / I64), and its metadata."""
    import json
    import struct
    with open(path, "rb") as f:
        (n,) = struct.unpack("<Q", f.read(8))
        header = json.loads(f.read(n))
        data = f.read()
    dtypes = {"F32": np.float32, "I64": np.int64, "F16": np.float16, "I32": np.int32}
    arrays = {}
    for key, v in header.items():
        if key == "__metadata__":
            continue
        begin, end = v["data_offsets"]
        arrays[key] = np.frombuffer(data[begin:end], dtype=dtypes[v["dtype"]]).reshape(v["shape"])
    return arrays, header.get("__metadata__", {})


def write_features(path, feats):
    with h5py.File(path, "w") as f:
        for name, d in feats.items():
            g = f.create_group(name)
            for key, value in d.items():
                g.create_dataset(key, data=value)


def test_matcher_equals_the_cli_on_the_parity_fixture(tmp_path):
    fixtures = os.path.join(SHARED, "fixtures", "sceneglue_reference")
    if not os.path.exists(os.path.join(fixtures, "small_io.safetensors")):
        pytest.skip("../shared/fixtures/sceneglue_reference is absent: the parity fixture check is skipped")
    io, _ = read_safetensors(os.path.join(fixtures, "small_io.safetensors"))
    weights = os.path.join(fixtures, "small_weights.safetensors")
    feats = {}
    for i, name in enumerate(("a.png", "b.png")):
        h, w = (int(v) for v in io["image%d_hw" % i].reshape(-1)[:2])
        feats[name] = {"keypoints": io["keypoints%d" % i][0].astype(np.float32),
                       "descriptors": io["descriptors%d" % i][0].astype(np.float32),
                       "scores": io["scores%d" % i][0].astype(np.float32), "image_size": np.array([w, h])}
    write_features(tmp_path / "features.h5", feats)
    (tmp_path / "pairs.txt").write_text("a.png b.png\n")
    run("match", "--pairs", tmp_path / "pairs.txt", "--features", tmp_path / "features.h5", "--weights", weights,
        "--precision", "fp32", "--threads", 1, "--out", tmp_path / "matches.h5")
    cli_matches, cli_scores = read_matches(tmp_path / "matches.h5", "a.png", "b.png")
    out = sceneglue.Matcher(weights=weights, precision="fp32", threads=1).match(feats["a.png"], feats["b.png"])
    np.testing.assert_array_equal(out["matches0"], cli_matches)
    np.testing.assert_array_equal(out["matching_scores0"], cli_scores)
    # And the official code's matches (the C++ parity tests check them at every layer).
    np.testing.assert_array_equal(out["matches0"], io["matches0"][0])


def test_matcher_equals_the_cli_on_sacre_coeur_pairs(tmp_path):
    images = os.path.join(SHARED, "data", "sacre_coeur", "mapping")
    if not os.path.isdir(images):
        pytest.skip("../shared/data/sacre_coeur is absent: the sacre_coeur check is skipped")
    names = sorted(os.listdir(images))[:3]
    (tmp_path / "list.txt").write_text("".join(n + "\n" for n in names))
    pairs = [(names[0], names[1]), (names[0], names[2]), (names[1], names[2])]
    (tmp_path / "pairs.txt").write_text("".join("%s %s\n" % p for p in pairs))
    run("extract", "--images", images, "--image-list", tmp_path / "list.txt", "--max-keypoints", 1024,
        "--out", tmp_path / "features.h5")
    run("match", "--pairs", tmp_path / "pairs.txt", "--features", tmp_path / "features.h5", "--threads", 2,
        "--out", tmp_path / "matches.h5")
    m = sceneglue.Matcher(threads=2)
    for a, b in pairs:
        out = m.match(read_features(tmp_path / "features.h5", a), read_features(tmp_path / "features.h5", b))
        cli_matches, cli_scores = read_matches(tmp_path / "matches.h5", a, b)
        np.testing.assert_array_equal(out["matches0"], cli_matches)
        np.testing.assert_array_equal(out["matching_scores0"], cli_scores)
        assert (out["matches0"] >= 0).sum() > 20  # not a vacuous comparison


def test_match_nn_returns_what_the_nn_matcher_writes(scene):
    f0 = read_features(scene / "features.h5", "a.pgm")
    f1 = read_features(scene / "features.h5", "b.pgm")
    matches0, _ = read_matches(scene / "matches_nn.h5", "a.pgm", "b.pgm")
    np.testing.assert_array_equal(sceneglue.match_nn(f0, f1, ratio=0.8)["matches0"], matches0)


def test_two_python_threads_give_the_same_matches(scene):
    f0 = read_features(scene / "features.h5", "a.pgm")
    f1 = read_features(scene / "features.h5", "b.pgm")
    expected = sceneglue.Matcher(threads=1).match(f0, f1)["matches0"]
    results = []

    def work():
        m = sceneglue.Matcher(threads=1)
        results.append([m.match(f0, f1)["matches0"] for _ in range(2)])

    threads = [threading.Thread(target=work) for _ in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for per_thread in results:
        for matches in per_thread:
            np.testing.assert_array_equal(matches, expected)


def test_refusals_name_what_was_expected(scene):
    f0 = read_features(scene / "features.h5", "a.pgm")
    bad = dict(f0, keypoints=f0["keypoints"][:, :1])
    with pytest.raises(ValueError, match=r"expected shape \(N, 2\), got \(\d+, 1\)"):
        sceneglue.match_nn(bad, f0)
    with pytest.raises(ValueError, match="expected shape"):
        sceneglue.extract(np.zeros((10, 10), dtype=np.float32))
    with pytest.raises(TypeError, match="unexpected keyword argument 'max_keypoint'.*valid:.*max_keypoints"):
        sceneglue.sfm(images=str(scene), out=str(scene / "ws"), max_keypoint=10)
    with pytest.raises(RuntimeError, match="no_such_weights"):
        sceneglue.Matcher(weights=str(scene / "no_such_weights.safetensors"))


def test_pipeline_functions_write_what_the_cli_writes(scene, tmp_path):
    summary = sceneglue.extract_folder(images=str(scene / "images"), out=str(tmp_path / "features.h5"),
                                       max_keypoints=512)
    assert summary["images_in_output"] == 2
    for name in ("a.pgm", "b.pgm"):
        np.testing.assert_array_equal(read_features(tmp_path / "features.h5", name)["keypoints"],
                                      read_features(scene / "features.h5", name)["keypoints"])
    matched = sceneglue.match_pairs(pairs=str(scene / "pairs.txt"), features=str(tmp_path / "features.h5"),
                                    matcher="nn", ratio=0.8, out=str(tmp_path / "matches.h5"))
    assert matched["pairs_matched"] == 1
    np.testing.assert_array_equal(read_matches(tmp_path / "matches.h5", "a.pgm", "b.pgm")[0],
                                  read_matches(scene / "matches_nn.h5", "a.pgm", "b.pgm")[0])
    refined = sceneglue.refine(features=str(tmp_path / "features.h5"), matches=str(tmp_path / "matches.h5"),
                               images=str(scene / "images"), out=str(tmp_path / "refined.h5"))
    assert refined["images"] == 2 and refined["tracks"] > 50
    moved = read_features(tmp_path / "refined.h5", "a.pgm")["keypoints"] - \
        read_features(tmp_path / "features.h5", "a.pgm")["keypoints"]
    assert np.abs(moved).max() <= 3.0 + 1e-4


@pytest.mark.skipif(shutil.which("colmap") is None, reason="COLMAP is not installed: sfm() needs its mapper")
def test_sfm_reconstructs_the_demo_scene(tmp_path):
    run("demo", "--out", tmp_path / "demo", "--num-images", 6, "--num-queries", 0, "--matcher", "nn")
    images = next(p for p in (tmp_path / "demo").rglob("mapping") if p.is_dir())
    result = sceneglue.sfm(images=str(images), out=str(tmp_path / "ws"), matcher="nn", max_keypoints=1024)
    assert (tmp_path / "ws" / "report.html").exists()
    sceneglue.sfm(images=str(images), out=str(tmp_path / "ws2"), matcher="nn", max_keypoints=1024, report=False)
    assert (tmp_path / "ws2" / "summary.json").exists() and not (tmp_path / "ws2" / "report.html").exists()
    assert result["num_images"] == 6
    assert result["registered_images"] == 6
    assert result["points3D"] > 100


def read_h5_tree(path):
    """Every dataset of an HDF5 file: name -> array."""
    out = {}
    with h5py.File(str(path), "r") as f:
        f.visititems(lambda name, obj: out.__setitem__(name, obj[()]) if isinstance(obj, h5py.Dataset) else None)
    return out


def test_sfm_from_python_writes_what_the_cli_writes(tmp_path):
    """The same options in Python and on the CLI: equal features.h5, matches.h5, database rows and summary.json
    (but timing, the command line and the workspace's own path)."""
    run("demo", "--out", tmp_path / "demo", "--num-images", 6, "--num-queries", 0, "--matcher", "nn")
    images = next(p for p in (tmp_path / "demo").rglob("mapping") if p.is_dir())
    # Our verifier is seeded; COLMAP's matches_importer is not (its geometries differ from run to run).
    options = dict(matcher="nn", max_keypoints=1024, refine=False, report=False, camera_mode="single",
                   verification="ours")
    sceneglue.sfm(images=str(images), out=str(tmp_path / "py"), **options)
    run("sfm", "--images", images, "--out", tmp_path / "cli", "--matcher", "nn", "--max-keypoints", 1024,
        "--no-refine", "--no-report", "--camera-mode", "single", "--verification", "ours")
    for name in ("features.h5", "matches.h5"):
        py, cli = read_h5_tree(tmp_path / "py" / name), read_h5_tree(tmp_path / "cli" / name)
        assert py.keys() == cli.keys() and len(py) > 0, name
        for key in py:
            if np.issubdtype(py[key].dtype, np.floating) and key.endswith("matching_scores0"):
                # The nn scores come from a GEMM whose summation order follows the BLAS threads: equal to rounding
                # (1 ulp in 5 of 985 scores in one CI run); keypoints, descriptors and match indices are exact.
                np.testing.assert_allclose(py[key], cli[key], rtol=1e-6, atol=1e-6, err_msg=name + ":" + key)
            else:
                np.testing.assert_array_equal(py[key], cli[key], err_msg=name + ":" + key)
    for table in ("cameras", "images", "keypoints", "matches", "two_view_geometries"):
        rows = []
        for ws in ("py", "cli"):
            with sqlite3.connect(str(tmp_path / ws / "database.db")) as db:
                rows.append(sorted(db.execute("SELECT * FROM " + table).fetchall()))
        assert rows[0] == rows[1] and rows[0], table

    def summary(ws):
        d = json.load(open(tmp_path / ws / "summary.json"))
        d.pop("command", None)
        for stage in d["stages"]:
            stage.pop("seconds")
        return json.loads(json.dumps(d).replace(str(tmp_path / ws), "WS"))
    assert summary("py") == summary("cli")


def test_pairs_and_progress_go_where_asked(scene, tmp_path):
    out = sceneglue.pairs(method="exhaustive", images=str(scene / "images"), out=str(tmp_path / "pairs.txt"))
    assert out["pairs"] == [("a.pgm", "b.pgm")]
    run("pairs", "exhaustive", "--images", scene / "images", "--out", tmp_path / "pairs_cli.txt")
    assert (tmp_path / "pairs.txt").read_text() == (tmp_path / "pairs_cli.txt").read_text()
    updates = []
    sceneglue.set_progress(updates.append)
    try:
        sceneglue.match_pairs(pairs=str(scene / "pairs.txt"), features=str(scene / "features.h5"), matcher="nn",
                              out=str(tmp_path / "matches.h5"))
    finally:
        sceneglue.set_progress(None)
    final = [u for u in updates if u["final"]]
    assert final and final[-1]["done"] == final[-1]["total"] == 1 and "ETA" in final[-1]["message"]
    with pytest.raises(TypeError, match="valid: "):
        sceneglue.pairs(methd="exhaustive")
    with pytest.raises(TypeError):
        sceneglue.set_progress(42)


@pytest.mark.skipif(shutil.which("colmap") is None, reason="COLMAP is not installed: the demo needs its mapper")
def test_localize_colmap_match_and_report_equal_the_cli(tmp_path):
    demo = tmp_path / "demo"
    run("demo", "--out", demo, "--num-images", 8, "--num-queries", 3, "--matcher", "nn")
    ws = demo / "sfm"
    model = next(p for p in (ws / "sparse").iterdir() if (p / "images.bin").exists())
    # localize() with the demo's own inputs gives the CLI's poses, byte for byte.
    args = dict(reference=str(model), queries=str(ws / "query_intrinsics.txt"),
                pairs=str(ws / "pairs_query_registered.txt"), features=str(ws / "query_features.h5"),
                matches=str(ws / "matches_query.h5"), names="full", skip_failed=True)
    result = sceneglue.localize(out=str(tmp_path / "poses_py.txt"), **args)
    run("localize", "--reference", model, "--queries", args["queries"], "--pairs", args["pairs"],
        "--features", args["features"], "--matches", args["matches"], "--names", "full", "--skip-failed",
        "--out", tmp_path / "poses_cli.txt")
    assert (tmp_path / "poses_py.txt").read_text() == (tmp_path / "poses_cli.txt").read_text()
    assert result["queries"] == 3 and result["localized"] == len(result["poses"]) == 3
    (qw, qx, qy, qz), t = result["poses"]["query/000.png"]
    assert abs(qw * qw + qx * qx + qy * qy + qz * qz - 1) < 1e-9 and len(t) == 3
    # colmap_match() fills a COLMAP database as `colmap-match` does.
    images = demo / "scene" / "mapping"
    subprocess.run(["colmap", "feature_extractor", "--database_path", str(tmp_path / "py.db"),
                    "--image_path", str(images), "--SiftExtraction.use_gpu", "0", "--SiftExtraction.num_threads", "1"],
                   check=True, capture_output=True)
    shutil.copy(tmp_path / "py.db", tmp_path / "cli.db")  # the same keypoints on both sides
    matched = sceneglue.colmap_match(database_path=str(tmp_path / "py.db"), exhaustive=True, matcher="nn")
    run("colmap-match", "--database_path", tmp_path / "cli.db", "--exhaustive", "--matcher", "nn")
    assert matched["pairs"] == 28 and matched["verified"] > 0
    rows = {}
    for name in ("py", "cli"):
        with sqlite3.connect(str(tmp_path / (name + ".db"))) as db:
            rows[name] = sorted(db.execute("SELECT pair_id, rows, data FROM matches").fetchall())
    assert rows["py"] == rows["cli"] and len(rows["py"]) == 28
    # import_() fills a database as `import` does.
    imp = dict(features=str(ws / "features.h5"), matches=str(ws / "matches.h5"), pairs=str(ws / "pairs.txt"))
    imported = sceneglue.import_(database=str(tmp_path / "import_py.db"), skip_geometric_verification=True, **imp)
    run("import", "--database", tmp_path / "import_cli.db", "--features", imp["features"], "--matches",
        imp["matches"], "--pairs", imp["pairs"], "--skip-geometric-verification")
    for table in ("images", "keypoints", "matches"):
        counts = []
        for name in ("import_py", "import_cli"):
            with sqlite3.connect(str(tmp_path / (name + ".db"))) as db:
                counts.append(db.execute("SELECT COUNT(*) FROM " + table).fetchone()[0])
        assert counts[0] == counts[1] > 0, table
    assert imported["images_added"] == 8 and imported["pairs_written"] == 28
    # triangulate() = `triangulate` on the same inputs.
    tri = sceneglue.triangulate(reference=str(model), images=str(images), out=str(tmp_path / "tri_py"), **imp)
    run("triangulate", "--reference", model, "--images", images, "--features", imp["features"], "--matches",
        imp["matches"], "--pairs", imp["pairs"], "--out", tmp_path / "tri_cli")
    assert tri["registered_images"] == 8 and tri["points3D"] > 100
    cli_points = read_registered_count_and_points(tmp_path / "tri_cli" / "model")
    assert cli_points == (tri["registered_images"], tri["points3D"])
    # merge() joins worker segments as `merge` does.
    for k in (0, 1):
        run("match", "--pairs", imp["pairs"], "--features", imp["features"], "--matcher", "nn", "--ratio", 0.8,
            "--worker", "%d/2" % k, "--out", tmp_path / "merged.h5")
    sceneglue.merge(out=str(tmp_path / "merged.h5"), workers=2, pairs=imp["pairs"])
    run("match", "--pairs", imp["pairs"], "--features", imp["features"], "--matcher", "nn", "--ratio", 0.8,
        "--out", tmp_path / "whole.h5")
    a, b = next(line.split() for line in open(imp["pairs"]))
    np.testing.assert_array_equal(read_matches(tmp_path / "merged.h5", a, b)[0],
                                  read_matches(tmp_path / "whole.h5", a, b)[0])
    page = sceneglue.report(workspace=str(demo))
    assert page["path"] == str(demo / "report.html") and page["queries"] == 3 and page["images"] == 8


def cli_flags(*command):
    """The flags `sceneglue COMMAND --help` lists, as keywords ('-' -> '_'); --help itself and the
    --no-X of a flag --X (its negation) left out."""
    out = subprocess.run([CLI, *command, "--help"], capture_output=True, text=True).stdout
    import re
    flags = {f[2:].replace("-", "_") for f in re.findall(r"(?m)^\s+(?:-h,)?(--[a-z][a-z0-9_-]*)", out)}
    return {f for f in flags if f != "help" and not (f.startswith("no_") and f[3:] in flags)}


def python_keywords(function):
    """The keywords a pipeline function accepts, from its own refusal of an unknown one."""
    with pytest.raises(TypeError) as error:
        getattr(sceneglue, function)(no_such_keyword=1)
    return set(str(error.value).split("valid: ")[1].split(", "))


COMMANDS = [
    ("extract_folder", ["extract"], set()), ("match_pairs", ["match"], set()), ("refine", ["refine"], set()),
    ("sfm", ["sfm"], set()), ("localize", ["localize"], set()), ("triangulate", ["triangulate"], set()),
    ("pairs", ["pairs", "exhaustive"], {"method"}), ("merge", ["merge"], set()), ("import_", ["import"], set()),
    ("colmap_match", ["colmap-match"], set()), ("report", ["report"], {"workspace"})]


@pytest.mark.parametrize("function,command,positionals", COMMANDS)
def test_keywords_are_the_cli_flags(function, command, positionals):
    """One declaration: the keywords of a pipeline function are exactly the flags of its command (with '_'),
    plus its positional arguments."""
    keywords, flags = python_keywords(function) - positionals, cli_flags(*command)
    assert keywords == flags, {"python only": sorted(keywords - flags), "cli only": sorted(flags - keywords)}


def cli_aliases(*command):
    """The other spellings a flag of `sceneglue COMMAND --help` has ("--database,--database_path"), as keywords."""
    out = subprocess.run([CLI, *command, "--help"], capture_output=True, text=True).stdout
    import re
    return {a[2:].replace("-", "_") for line in re.findall(r"(?m)^\s+--[a-z][a-z0-9_-]*((?:,--[a-z][a-z0-9_-]*)+)", out)
            for a in line.split(",")[1:]}


@pytest.mark.parametrize("function,command,positionals", COMMANDS)
def test_cli_aliases_are_keywords_too(function, command, positionals):
    """COLMAP's and HLoc's spellings (--database_path, --image_path, --model) work as keywords as well."""
    for alias in cli_aliases(*command):
        try:
            getattr(sceneglue, function)(**{alias: None})  # None: the default; then the step refuses what is missing
        except TypeError as error:
            assert "unexpected keyword" not in str(error), (alias, error)
        except (RuntimeError, ValueError):
            pass


def test_colmap_spellings_are_accepted_everywhere_they_mean_the_same(tmp_path):
    out = subprocess.run([CLI, "extract", "--image_path", str(tmp_path), "--out", str(tmp_path / "f.h5")],
                         capture_output=True, text=True)
    assert "--image_path" not in out.stderr and "no images" in (out.stdout + out.stderr).lower(), out.stderr
    for command, alias in (("colmap-match", "--database_path"), ("sfm", "--output_path"), ("import", "--database_path"),
                           ("pairs", "--model"), ("triangulate", "--image_path")):
        assert alias[2:] in cli_aliases(*(command.split() if command != "pairs" else ["pairs", "poses"])), command


def test_keywords_and_flags_refuse_the_same_values(tmp_path):
    """A value out of bounds or outside the choices is refused by both, naming the option."""
    for bad in (dict(max_keypoints=5), dict(matcher="superglue"), dict(refined_max_error=-1.0)):
        (keyword, value), = bad.items()
        with pytest.raises((RuntimeError, ValueError)) as error:
            sceneglue.sfm(images=str(tmp_path), out=str(tmp_path / "ws"), **bad)
        assert keyword in str(error.value), error.value
        flag = "--" + keyword.replace("_", "-")
        cli = subprocess.run([CLI, "sfm", "--images", str(tmp_path), "--out", str(tmp_path / "ws"), flag, str(value)],
                             capture_output=True, text=True)
        assert cli.returncode == 1 and flag in cli.stderr, cli.stderr
    assert not (tmp_path / "ws").exists()


def test_hloc_adapter_through_a_stand_in_of_hlocs_interface(scene, tmp_path, monkeypatch):
    pytest.importorskip("torch", reason="python3-torch is not installed: the HLoc adapter needs torch")
    monkeypatch.syspath_prepend(os.path.join(os.path.dirname(__file__), "hloc_standin"))
    import hloc.match_features
    sceneglue.hloc.register()
    hloc.match_features.main({"output": "matches-sceneglue", "model": {"name": "sceneglue", "threads": 2}},
                             str(scene / "pairs.txt"), features=str(scene / "features.h5"),
                             matches=str(tmp_path / "matches.h5"))
    expected, scores = read_matches(scene / "matches_sceneglue.h5", "a.pgm", "b.pgm")
    got, got_scores = read_matches(tmp_path / "matches.h5", "a.pgm", "b.pgm")
    assert got.dtype == np.int16 and got_scores.dtype == np.float16
    np.testing.assert_array_equal(got.astype(np.int32), expected)
    np.testing.assert_array_equal(got_scores, scores.astype(np.float16))


def test_real_hloc_when_installed(scene, tmp_path):
    hloc = pytest.importorskip("hloc", reason="HLoc is not installed here (the stand-in test covers the interface)")
    if "hloc_standin" in (getattr(hloc, "__file__", "") or ""):
        pytest.skip("only the stand-in is importable")
    import hloc.match_features
    sceneglue.hloc.register()
    hloc.match_features.main({"output": "matches-sceneglue", "model": {"name": "sceneglue"}},
                             scene / "pairs.txt", features=scene / "features.h5", matches=tmp_path / "matches.h5")
    assert (tmp_path / "matches.h5").exists()
