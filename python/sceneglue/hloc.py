"""SceneGlue as an HLoc matcher, written from HLoc's documented interface.

HLoc finds a matcher with `hloc.utils.base_model.dynamic_load(hloc.matchers, name)`: it imports
`hloc.matchers.<name>` and takes its one class deriving from `BaseModel` whose `__module__` is that
path. `register()` installs such a module, so that

    sceneglue.hloc.register()
    hloc.match_features.main({"output": "matches-sceneglue", "model": {"name": "sceneglue"}}, pairs,
                             features=..., matches=...)

works with HLoc unmodified. `_forward` receives torch tensors with a batch dimension of 1
(`keypoints0 [1 x N x 2]`, `descriptors0 [1 x D x N]`, `scores0 [1 x N]`, `image_size0`, and
`scales0` / `orientations0` when the features file has them; `image0` / `image1` only carry the
image size) and returns `matches0 [1 x N]` (-1: unmatched) and `matching_scores0 [1 x N]`.
"""
import sys
import types

MODULE_NAME = "hloc.matchers.sceneglue"

# conf keys -> sceneglue.Matcher keyword arguments (None: the Matcher's default).
DEFAULT_CONF = {
    "weights": None,
    "precision": "auto",
    "threads": 0,
    "match_threshold": None,
    "keypoint_budget": 0,
    "prune_visibility": 0.0,
    "engine": "fast",
}


def _features_of(data, i):
    """One image's arrays from HLoc's batch (batch size 1)."""
    def array(key):
        return data[key][0].detach().cpu().float().numpy()

    feats = {"keypoints": array(f"keypoints{i}"), "descriptors": array(f"descriptors{i}")}
    for key in ("scores", "scales", "orientations"):
        if f"{key}{i}" in data:
            feats[key] = array(f"{key}{i}")
    if f"image_size{i}" in data:
        feats["image_size"] = data[f"image_size{i}"].reshape(-1)[:2].detach().cpu().numpy().astype("int64")
    else:  # image{i} is [1 x C x H x W]: only its size is meaningful
        h, w = data[f"image{i}"].shape[-2:]
        feats["image_size"] = [int(w), int(h)]
    return feats


def _make_matcher_class(base_model):
    import torch

    from . import Matcher

    class SceneGlue(base_model):
        default_conf = dict(DEFAULT_CONF)
        required_inputs = ["image0", "keypoints0", "descriptors0", "image1", "keypoints1", "descriptors1"]

        def _init(self, conf):
            kwargs = {k: v for k, v in conf.items() if k in DEFAULT_CONF and v is not None}
            self.matcher = Matcher(**kwargs)

        def _forward(self, data):
            out = self.matcher.match(_features_of(data, 0), _features_of(data, 1))
            return {
                "matches0": torch.from_numpy(out["matches0"].astype("int64"))[None],
                "matching_scores0": torch.from_numpy(out["matching_scores0"])[None],
            }

    SceneGlue.__module__ = MODULE_NAME
    SceneGlue.__qualname__ = "SceneGlue"
    return SceneGlue


def register():
    """Installs `hloc.matchers.sceneglue` (HLoc and torch must be importable); returns the module."""
    import hloc.matchers
    from hloc.utils.base_model import BaseModel

    module = types.ModuleType(MODULE_NAME, "SceneGlue-C++ as an HLoc matcher (installed by sceneglue.hloc.register)")
    module.SceneGlue = _make_matcher_class(BaseModel)
    sys.modules[MODULE_NAME] = module
    hloc.matchers.sceneglue = module
    return module
