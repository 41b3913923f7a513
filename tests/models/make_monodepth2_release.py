#!/usr/bin/python3
"""Writes stand-ins for Monodepth2's official encoder.pth and depth.pth.

Usage: make_monodepth2_release.py OUT_DIR [--wide-decoder]

The tensors carry the official release's names and shapes (torchvision's
ResNet-18 with its classifier, the decoder's ModuleList with the two kinds of
convolution wrappers, and the release's non-tensor entries), each filled with
its own index, so a test can tell where every one of them went. The names are
written here from the published layout, not from the converter. OUT_DIR also
gets keys.txt: one "index name" line per tensor.
"""
import os
import sys

import torch


def resnet18_state():
    s = {}

    def bn(prefix, c):
        s[prefix + ".weight"] = (c,)
        s[prefix + ".bias"] = (c,)
        s[prefix + ".running_mean"] = (c,)
        s[prefix + ".running_var"] = (c,)
        s[prefix + ".num_batches_tracked"] = ()

    s["encoder.conv1.weight"] = (64, 3, 7, 7)
    bn("encoder.bn1", 64)
    widths = [64, 64, 128, 256, 512]
    for layer in range(1, 5):
        cin, cout = widths[layer - 1], widths[layer]
        for block in range(2):
            p = f"encoder.layer{layer}.{block}"
            first_in = cin if block == 0 else cout
            s[p + ".conv1.weight"] = (cout, first_in, 3, 3)
            bn(p + ".bn1", cout)
            s[p + ".conv2.weight"] = (cout, cout, 3, 3)
            bn(p + ".bn2", cout)
            if block == 0 and layer > 1:
                s[p + ".downsample.0.weight"] = (cout, cin, 1, 1)
                bn(p + ".downsample.1", cout)
    s["encoder.fc.weight"] = (1000, 512)
    s["encoder.fc.bias"] = (1000,)
    return s


def decoder_state(dec):
    enc = [64, 64, 128, 256, 512]
    s, n = {}, 0
    for i in range(4, -1, -1):
        cin = enc[4] if i == 4 else dec[i + 1]
        s[f"decoder.{n}.conv.conv.weight"] = (dec[i], cin, 3, 3)
        s[f"decoder.{n}.conv.conv.bias"] = (dec[i],)
        n += 1
        cin = dec[i] + (enc[i - 1] if i > 0 else 0)
        s[f"decoder.{n}.conv.conv.weight"] = (dec[i], cin, 3, 3)
        s[f"decoder.{n}.conv.conv.bias"] = (dec[i],)
        n += 1
    for sc in range(4):
        s[f"decoder.{n}.conv.weight"] = (1, dec[sc], 3, 3)
        s[f"decoder.{n}.conv.bias"] = (1,)
        n += 1
    return s


def main():
    out = sys.argv[1]
    dec = [16, 32, 64, 128, 256]
    if "--wide-decoder" in sys.argv:
        dec = [32, 64, 128, 256, 512]
    os.makedirs(out, exist_ok=True)
    index = 0
    lines = []
    for name, shapes, extra in (("encoder.pth", resnet18_state(), {"height": 192, "width": 640,
                                                                  "use_stereo": False}),
                                ("depth.pth", decoder_state(dec), {})):
        state = {}
        for key, shape in shapes.items():
            dtype = torch.int64 if key.endswith("num_batches_tracked") else torch.float32
            state[key] = torch.full(shape, index, dtype=dtype)
            lines.append(f"{index} {key}")
            index += 1
        state.update(extra)
        torch.save(state, os.path.join(out, name))
    with open(os.path.join(out, "keys.txt"), "w") as f:
        f.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
