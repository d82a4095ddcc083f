"""SceneGlue-C++ from Python.

Arrays in, arrays out (HLoc's shapes, no files):
    feats = sceneglue.extract("image.jpg", max_keypoints=2048)   # or an (H, W) / (H, W, 3) RGB uint8 array
    m = sceneglue.Matcher(precision="auto", threads=0)            # keyword arguments = `sceneglue match` flags
    out = m.match(feats0, feats1)                                  # matches0 [N0] int32, matching_scores0 [N0]
    sceneglue.match_nn(feats0, feats1, ratio=0.8)
Pipeline steps (keyword = CLI flag with '_', unknown keywords raise TypeError listing the valid ones):
    sceneglue.sfm(images=..., out=..., matcher="sceneglue", refine=False)
    sceneglue.extract_folder(images=..., out="features.h5"), sceneglue.match_pairs(pairs=..., features=..., out=...)
    sceneglue.refine(features=..., matches=..., images=..., out=...)
    sceneglue.pairs(method="exhaustive", images=..., out=...), sceneglue.import_(database=..., features=..., matches=...)
    sceneglue.colmap_match(database_path=..., exhaustive=True), sceneglue.triangulate(...), sceneglue.merge(...)
    sceneglue.localize(reference=..., queries=..., pairs=..., features=..., matches=..., out=...)
    sceneglue.report(workspace=...)   # the HTML page of a workspace
Progress (with ETA) goes to the logger "sceneglue" (INFO); sceneglue.set_progress(callback) sends each
update to callback(dict) instead, set_progress("stderr") back to the CLI's lines.
HLoc: sceneglue.hloc.register() installs `hloc.matchers.sceneglue` (needs torch and hloc; the core never imports them).
"""
import atexit
import logging

from ._sceneglue import (Error, Matcher, __version__, _set_progress_sink, colmap_match, extract, extract_folder,
                         import_, localize, match_nn, match_pairs, merge, pairs, refine, report, sfm, triangulate)

__all__ = ["Error", "Matcher", "__version__", "colmap_match", "extract", "extract_folder", "import_", "localize",
           "match_nn", "match_pairs", "merge", "pairs", "refine", "report", "set_progress", "sfm", "triangulate",
           "hloc"]

logger = logging.getLogger("sceneglue")


def _log_progress(update):
    logger.info(update["message"])


def set_progress(callback=None):
    """Where progress updates go: None (default) the "sceneglue" logger at INFO, a callable
    callback(dict(label, unit, done, total, elapsed_seconds, rate, eta_seconds, final, message)),
    or "stderr" (the CLI's own lines)."""
    if callback == "stderr":
        _set_progress_sink(None)
    elif callback is None:
        _set_progress_sink(_log_progress)
    elif callable(callback):
        _set_progress_sink(callback)
    else:
        raise TypeError("set_progress: expected None, a callable or 'stderr', got %r" % (callback,))


set_progress(None)
# The sink holds a Python object: drop it before the interpreter goes away.
atexit.register(_set_progress_sink, None)


def __getattr__(name):
    # `sceneglue.hloc` is imported on first use: it needs torch, the core does not.
    if name == "hloc":
        import importlib
        return importlib.import_module(".hloc", __name__)
    raise AttributeError(f"module 'sceneglue' has no attribute {name!r}")
