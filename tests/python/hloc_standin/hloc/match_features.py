"""The data path of HLoc's match_features.main: per pair, every dataset of both images' feature groups
as `<name>0` / `<name>1` float32 tensors with a batch dimension of 1, `image0` / `image1` as
uninitialised [1 x 1 x H x W] tensors, the model's matches0 / matching_scores0 stored as int16 /
float16 under the pair's group."""
import h5py
import numpy as np
import torch

from . import matchers
from .utils.base_model import dynamic_load


def names_to_pair(name0, name1, separator="/"):
    return separator.join((name0.replace("/", "-"), name1.replace("/", "-")))


def main(conf, pairs, features, matches):
    model_class = dynamic_load(matchers, conf["model"]["name"])
    model = model_class(conf["model"]).eval()
    pair_list = [line.split() for line in open(pairs) if line.strip()]
    with h5py.File(features, "r") as fin, h5py.File(matches, "a") as fout:
        for name0, name1 in pair_list:
            data = {}
            for i, name in enumerate((name0, name1)):
                group = fin[name]
                for key, dataset in group.items():
                    data[f"{key}{i}"] = torch.from_numpy(dataset[()].astype(np.float32))[None]
                w, h = (int(v) for v in group["image_size"][()])
                data[f"image{i}"] = torch.empty((1, 1, h, w))
            with torch.no_grad():
                pred = model(data)
            group = fout.require_group(names_to_pair(name0, name1))
            group.create_dataset("matches0", data=pred["matches0"][0].cpu().numpy().astype(np.int16))
            group.create_dataset("matching_scores0", data=pred["matching_scores0"][0].cpu().numpy().astype(np.float16))
