#!/usr/bin/env python3
"""Convert an official SceneGlue checkpoint (.ckpt / .pth) into safetensors.

For users who have PyTorch; the C++ build and tests never need it.

    python3 scripts/convert_checkpoint.py official.ckpt sceneglue.safetensors \
        [--config config.json] [--prefix matcher.] [--superpoint-out superpoint_ms.safetensors]

The matcher keys keep their official names (wave_kenc.*, gnn.PF.*, gnn.grouping.*,
final_proj.*, bin_score), so `sceneglue` loads the result strictly without renaming.
The model config (official keys) is written to __metadata__["config"]; without
--config the official default_config is used.
"""
import argparse
import json
import struct
import sys

import torch

DEFAULT_CONFIG = {
    "descriptor_dim": 256, "embed_dim": [256, 256], "depths": [9], "num_heads": [4],
    "x_ratio": 4, "m_ratio": 4, "mlp_ratio": 2, "sinkhorn_iterations": 40,
    "match_threshold": 0.2, "num_group_tokens": [2, 0], "num_output_groups": [2],
    "attention_dropout": 0.0, "hard_assignment": True, "hard_score": False,
    "keypoint_encoder": [32, 64, 128, 256],
}
MATCHER_ROOTS = ("wave_kenc.", "gnn.", "final_proj.", "bin_score")
SUPERPOINT_ROOTS = ("conv1a.", "conv1b.", "conv2a.", "conv2b.", "conv3a.", "conv3b.", "conv4a.",
                    "conv4b.", "convPa.", "convPb.", "convDa.", "convDb.", "lin0.", "lin1.",
                    "lin2.", "merge.")
DTYPES = {torch.float32: "F32", torch.float16: "F16", torch.bfloat16: "BF16", torch.int64: "I64"}


def write_safetensors(path, tensors, metadata):
    header = {"__metadata__": metadata}
    blobs, offset = [], 0
    for name, tensor in tensors.items():
        tensor = tensor.detach().cpu().contiguous()
        if tensor.dtype not in DTYPES:
            tensor = tensor.float() if tensor.is_floating_point() else tensor.long()
        data = tensor.view(-1).view(torch.uint8).numpy().tobytes() if tensor.numel() else b""
        header[name] = {"dtype": DTYPES[tensor.dtype], "shape": list(tensor.shape),
                        "data_offsets": [offset, offset + len(data)]}
        blobs.append(data)
        offset += len(data)
    text = json.dumps(header, separators=(",", ":"))
    text += " " * ((8 - len(text) % 8) % 8)
    with open(path, "wb") as f:
        f.write(struct.pack("<Q", len(text)))
        f.write(text.encode())
        for blob in blobs:
            f.write(blob)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("checkpoint")
    parser.add_argument("output")
    parser.add_argument("--config", help="JSON file with the model config (official keys)")
    parser.add_argument("--prefix", default="", help="key prefix to strip, e.g. 'matcher.' or 'module.'")
    parser.add_argument("--superpoint-out", help="also write the multi-scale SuperPoint weights here")
    args = parser.parse_args()

    checkpoint = torch.load(args.checkpoint, map_location="cpu")
    state = checkpoint
    for key in ("state_dict", "model", "model_state_dict"):
        if isinstance(state, dict) and key in state and isinstance(state[key], dict):
            state = state[key]
    state = {k[len(args.prefix):] if args.prefix and k.startswith(args.prefix) else k: v
             for k, v in state.items() if torch.is_tensor(v)}
    config = dict(DEFAULT_CONFIG)
    if args.config:
        with open(args.config) as f:
            config.update(json.load(f))
    matcher = {k: v for k, v in state.items() if k.startswith(MATCHER_ROOTS)}
    if not matcher:
        sys.exit(f"{args.checkpoint}: no matcher keys found (try --prefix); first keys: {list(state)[:5]}")
    write_safetensors(args.output, matcher, {"format": "SceneGlue weights converted from " + args.checkpoint,
                                             "config": json.dumps(config)})
    print(f"wrote {len(matcher)} matcher tensors to {args.output}")
    if args.superpoint_out:
        superpoint = {k: v for k, v in state.items() if k.startswith(SUPERPOINT_ROOTS)}
        write_safetensors(args.superpoint_out, superpoint, {"format": "SuperPoint-MS weights converted from " + args.checkpoint})
        print(f"wrote {len(superpoint)} SuperPoint-MS tensors to {args.superpoint_out}")


if __name__ == "__main__":
    main()
