"""`sceneglue report` pages opened in a real browser (headless Chromium, software
rendering, networking off): the demo workspace's page (SfM + localization) and
a colmap-match database's page. Skipped, saying so, where no Chromium is
installed (scripts/setup.sh installs Debian's `chromium`).

SCENEGLUE_REPORT_SCREENSHOT=path.png also writes the README's screenshot."""
import json
import os
import shutil
import struct
import subprocess
import tempfile

import pytest

from cdp_browser import Browser, find_chromium

CLI = os.environ.get("SCENEGLUE_CLI", "sceneglue")
CHROMIUM = find_chromium()
BACKGROUND = (16, 20, 28)  # the 3D view's clear colour (report.js)

pytestmark = pytest.mark.skipif(CHROMIUM is None, reason="no chromium installed (apt install chromium): "
                                                         "the report page's browser test is skipped")


def run(args, cwd=None):
    proc = subprocess.run(args, cwd=cwd, capture_output=True, text=True)
    assert proc.returncode == 0, "%s failed:\n%s\n%s" % (" ".join(args), proc.stdout[-3000:], proc.stderr[-3000:])
    return proc.stdout


def read_registered_names(model_dir):
    """Image names of a COLMAP images.bin (the registered images)."""
    names = set()
    with open(os.path.join(model_dir, "images.bin"), "rb") as f:
        (count,) = struct.unpack("<Q", f.read(8))
        for _ in range(count):
            f.read(4 + 8 * 7 + 4)  # image_id, qvec, tvec, camera_id
            name = b""
            while True:
                c = f.read(1)
                if c == b"\0":
                    break
                name += c
            (num_points,) = struct.unpack("<Q", f.read(8))
            f.read(num_points * 24)
            names.add(name.decode())
    return names


@pytest.fixture(scope="module")
def workdir():
    path = tempfile.mkdtemp(prefix="sceneglue_report_test_")
    yield path
    shutil.rmtree(path, ignore_errors=True)


@pytest.fixture(scope="module")
def demo(workdir):
    out = os.path.join(workdir, "demo")
    run([CLI, "demo", "--out", out, "--matcher", "nn", "--num-images", "10", "--num-queries", "3"])
    assert os.path.exists(os.path.join(out, "report.html")), "demo did not write report.html"
    return out


@pytest.fixture(scope="module")
def browser():
    b = Browser(CHROMIUM)
    yield b
    b.close()


def canvas_signature(browser):
    return browser.evaluate("""(() => {
      const c = document.getElementById('viewer');
      const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
      let drawn = 0, hash = 0;
      for (let i = 0; i < d.length; i += 4) {
        if (d[i] !== %d || d[i + 1] !== %d || d[i + 2] !== %d) drawn++;
        hash = (hash * 31 + d[i] + 7 * d[i + 1] + 13 * d[i + 2]) >>> 0;
      }
      return [drawn, hash];
    })()""" % BACKGROUND)


def test_demo_page(demo, browser):
    page = os.path.join(demo, "report.html")
    browser.open(page)
    assert browser.evaluate("document.body.dataset.ready") == "1", "the page's script did not finish"
    assert browser.errors() == []
    assert browser.requests() == [], "the page fetched something"

    # Summary numbers = demo_report.json (the numbers `demo` printed).
    report = json.load(open(os.path.join(demo, "demo_report.json")))
    summary = browser.evaluate("""Object.fromEntries(Array.from(document.querySelectorAll('#summary-table tr'))
        .map(r => [r.dataset.key, [JSON.parse(r.dataset.value), r.querySelector('.value').textContent]]))""")
    for key in ("images", "registered_images", "points3D", "median_position_error_m", "median_rotation_error_deg"):
        value, text = summary[key]
        assert value == report[key], key
        assert abs(float(text) - report[key]) <= 5e-4 * max(1.0, abs(report[key])), (key, text, report[key])
    for i, recall in enumerate(report["query_recall_aachen"]):
        assert summary["query_recall_aachen_%d" % i][0] == recall

    # One row per image, "registered" as in the model.
    mapping = sorted(os.listdir(os.path.join(demo, "scene", "mapping")))
    rows = browser.evaluate("""Array.from(document.querySelectorAll('#image-table tr[data-row]'))
        .map(r => [r.dataset.name, r.dataset.registered === '1'])""")
    assert sorted(name for name, _ in rows) == mapping
    sfm_summary = json.load(open(os.path.join(demo, "sfm", "summary.json")))
    model_dir = os.path.join(demo, "sfm", "sparse", os.path.basename(sfm_summary["best_model"]))
    registered = read_registered_names(model_dir)
    assert {name for name, reg in rows if reg} == registered
    # Sorting by a column reorders the rows.
    browser.evaluate("document.querySelector('#image-table th[data-column=observations]').click()")
    observations = browser.evaluate("""Array.from(document.querySelectorAll('#image-table tr[data-row]'))
        .map(r => parseFloat(r.children[5].dataset.sort))""")
    assert observations == sorted(observations)

    # The pair matrix is N x N.
    n = browser.evaluate("[+document.getElementById('pair-matrix').dataset.rows, "
                         "+document.getElementById('pair-matrix').dataset.cols]")
    assert n == [len(mapping), len(mapping)]

    # Clicking a camera shows its name.
    browser.evaluate("document.getElementById('viewer').scrollIntoView()")
    cameras = browser.evaluate("window.sceneglueReport.data.cameras.map(c => c.name)")
    visible = browser.evaluate("window.sceneglueReport.viewer.visibleCameras()")
    assert visible, "no camera is in view"
    index = visible[0]
    x, y = browser.evaluate("window.sceneglueReport.viewer.cameraScreenPosition(%d)" % index)
    browser.click(x, y)
    info = browser.evaluate("[document.getElementById('camera-info').dataset.name, "
                            "document.getElementById('camera-info').textContent]")
    assert info[0] == cameras[index] and cameras[index] in info[1]

    # The 3D view drew something, and a drag changes it.
    browser.evaluate("document.getElementById('viewer').scrollIntoView()")
    drawn, before = canvas_signature(browser)
    assert drawn > 500, "the 3D view drew %d non-background pixels" % drawn
    rect = browser.evaluate("(() => { const r = document.getElementById('viewer').getBoundingClientRect();"
                            " return [r.left, r.top, r.width, r.height]; })()")
    cx, cy = rect[0] + rect[2] / 2, rect[1] + rect[3] / 2
    browser.drag(cx, cy, cx + 120, cy + 40)
    drawn_after, after = canvas_signature(browser)
    assert after != before and drawn_after > 500

    # The localization rows equal the localize log.
    logs = json.load(open(os.path.join(demo, "sfm", "query_poses.txt_logs.json")))
    queries = browser.evaluate("""Array.from(document.querySelectorAll('#query-table tr[data-row]'))
        .map(r => [r.dataset.name, r.dataset.success === '1', r.children[5].textContent])""")
    assert sorted(queries) == sorted([q["name"], q["success"], str(q["inliers"])] for q in logs)
    assert browser.evaluate("document.querySelectorAll('#query-table details img').length") == \
        sum(q["success"] for q in logs)
    assert browser.errors() == []

    shot = os.environ.get("SCENEGLUE_REPORT_SCREENSHOT")
    if shot:
        browser.evaluate("window.scrollTo(0, 0)")
        browser.screenshot(shot)


def test_colmap_match_page(demo, workdir, browser):
    colmap = shutil.which("colmap")
    if colmap is None:
        pytest.skip("no colmap binary: the colmap-match page is not checked")
    ws = os.path.join(workdir, "colmap_match")
    os.makedirs(os.path.join(ws, "sparse"))
    images = os.path.join(demo, "scene", "mapping")
    database = os.path.join(ws, "database.db")
    run([colmap, "feature_extractor", "--database_path", database, "--image_path", images,
         "--ImageReader.single_camera", "1", "--SiftExtraction.use_gpu", "0", "--SiftExtraction.num_threads", "2"])
    run([CLI, "colmap-match", "--database_path", database, "--exhaustive", "--matcher", "nn"])
    run([colmap, "mapper", "--database_path", database, "--image_path", images, "--output_path",
         os.path.join(ws, "sparse"), "--Mapper.num_threads", "2"])
    model = os.path.join(ws, "sparse", "0")
    run([CLI, "report", "--database", database, "--model", model, "--images", images])
    page = os.path.join(ws, "report.html")
    browser.open(page)
    assert browser.evaluate("document.body.dataset.ready") == "1"
    assert browser.errors() == []
    assert browser.requests() == []
    names = sorted(os.listdir(images))
    rows = browser.evaluate("""Array.from(document.querySelectorAll('#image-table tr[data-row]'))
        .map(r => [r.dataset.name, r.dataset.registered === '1'])""")
    assert sorted(name for name, _ in rows) == names
    assert {name for name, reg in rows if reg} == read_registered_names(model)
    assert browser.evaluate("+document.getElementById('pair-matrix').dataset.rows") == len(names)
    registered = browser.evaluate("+document.querySelector('#summary-table tr[data-key=registered_images]')"
                                  ".dataset.value")
    assert registered == len(read_registered_names(model))
    assert browser.evaluate("document.querySelectorAll('#pairs figure img').length") > 0
