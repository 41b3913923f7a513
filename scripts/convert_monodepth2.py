#!/usr/bin/python3
"""Converts Monodepth2's published depth weights for fbd-train's --init.

Usage: convert_monodepth2.py ENCODER.pth DEPTH.pth OUT.pt

ENCODER.pth and DEPTH.pth are the two files of an official Monodepth2 release
(a ResNet-18 model folder such as mono_640x192 or mono+stereo_640x192; the
pose files are not needed). OUT.pt holds the same tensors under the names of
the workbench's network (lib/fbd/models/monodepth.h), in a file LibTorch reads
without Python:

  {"format": "fbd-monodepth2-weights", "version": 1,
   "trained_height": H, "trained_width": W, "weights": {name: tensor}}

Every tensor of the release must find a name, and every name must be filled
exactly once; otherwise nothing is written and the exit status is 2. The
encoder's ImageNet classifier (encoder.fc.*) is dropped: the depth network has
no use for it. Needs Debian's python3-torch (scripts/install-deps.sh).
"""
import os
import re
import sys

FORMAT = "fbd-monodepth2-weights"

# The official decoder keeps its blocks in one ModuleList, in the order they
# were made: for i = 4 ... 0 the pair ("upconv", i, 0), ("upconv", i, 1), then
# the four ("dispconv", s) heads. Index -> our block name.
DECODER_BLOCKS = [f"upconv_{i}_{j}" for i in range(4, -1, -1) for j in (0, 1)]
DECODER_BLOCKS += [f"dispconv_{s}" for s in range(4)]


def fail(path, why):
    print(f"error: {path}: {why}", file=sys.stderr)
    sys.exit(2)


def encoder_name(key):
    """An official encoder key -> ours, None to drop, or raises KeyError."""
    if not key.startswith("encoder."):
        raise KeyError(key)
    rest = key[len("encoder."):]
    if rest.startswith("fc."):
        return None
    rest = re.sub(r"^conv1\.", "stem_conv.", rest)
    rest = re.sub(r"^bn1\.", "stem_bn.", rest)
    # torchvision's strided shortcut is "downsample"; ours is "projection".
    rest = re.sub(r"^(layer[1-4]\.\d+)\.downsample\.([01])\.", r"\1.projection.\2.", rest)
    if not re.match(r"^(stem_conv|stem_bn|layer[1-4]\.\d+\.(conv[12]|bn[12]|projection\.[01]))\.",
                    rest):
        raise KeyError(key)
    return "encoder." + rest


def decoder_name(key):
    m = re.match(r"^decoder\.(\d+)\.(conv\.conv|conv)\.(weight|bias)$", key)
    if not m:
        raise KeyError(key)
    index, inner, what = int(m.group(1)), m.group(2), m.group(3)
    if index >= len(DECODER_BLOCKS):
        raise KeyError(key)
    block = DECODER_BLOCKS[index]
    # Up-path blocks wrap their 3x3 convolution once more (ConvBlock ->
    # Conv3x3 -> Conv2d) than the heads (Conv3x3 -> Conv2d).
    if (inner == "conv.conv") != block.startswith("upconv"):
        raise KeyError(key)
    return f"decoder.{block}.conv.{what}"


def load(path):
    import torch
    try:
        state = torch.load(path, map_location="cpu")
    except Exception as e:  # noqa: BLE001 - any failure is the file's
        fail(path, f"not a PyTorch file ({e})")
    if not isinstance(state, dict):
        fail(path, f"holds a {type(state).__name__}, not a state dict")
    return state


def convert(encoder_path, depth_path):
    import torch
    weights, meta = {}, {}
    for path, state, rename in ((encoder_path, load(encoder_path), encoder_name),
                                (depth_path, load(depth_path), decoder_name)):
        for key, value in state.items():
            if not torch.is_tensor(value):
                meta[key] = value  # the release records height, width, use_stereo
                continue
            try:
                name = rename(key)
            except KeyError:
                fail(path, f"'{key}' is not a parameter of Monodepth2's ResNet-18 depth network")
            if name is None:
                continue
            if name in weights:
                fail(path, f"'{key}' fills '{name}' a second time")
            weights[name] = value.detach().clone().contiguous()
    if not any(k.startswith("encoder.") for k in weights):
        fail(encoder_path, "holds no encoder weights (is it the depth decoder or a pose file?)")
    if not any(k.startswith("decoder.") for k in weights):
        fail(depth_path, "holds no depth-decoder weights (is it the encoder or a pose file?)")
    return weights, meta


def main():
    if len(sys.argv) != 4:
        print(__doc__, file=sys.stderr)
        sys.exit(2)
    encoder_path, depth_path, out = sys.argv[1:]
    for p in (encoder_path, depth_path):
        if not os.path.isfile(p):
            fail(p, "no such file")
    try:
        import torch
    except ImportError:
        fail("python3-torch", "is not installed (run scripts/install-deps.sh)")
    weights, meta = convert(encoder_path, depth_path)
    record = {"format": FORMAT, "version": 1,
              "trained_height": int(meta.get("height", 0)),
              "trained_width": int(meta.get("width", 0)),
              "weights": weights}
    # A plain dict of plain values: LibTorch's pickle reader knows no Python
    # classes such as OrderedDict.
    tmp = out + ".tmp"
    torch.save(record, tmp)
    os.replace(tmp, out)
    print(f"convert_monodepth2: {len(weights)} tensors -> {out}"
          f" (trained at {record['trained_width']}x{record['trained_height']})")


if __name__ == "__main__":
    main()
