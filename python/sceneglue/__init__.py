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
HLoc: sceneglue.hloc.register() installs `hloc.matchers.sceneglue` (needs torch and hloc; the core never imports them).
"""
from ._sceneglue import (Error, Matcher, __version__, extract, extract_folder, match_nn, match_pairs, refine,
                         sfm)

__all__ = ["Error", "Matcher", "__version__", "extract", "extract_folder", "match_nn", "match_pairs", "refine",
           "sfm", "hloc"]


def __getattr__(name):
    # `sceneglue.hloc` is imported on first use: it needs torch, the core does not.
    if name == "hloc":
        import importlib
        return importlib.import_module(".hloc", __name__)
    raise AttributeError(f"module 'sceneglue' has no attribute {name!r}")
