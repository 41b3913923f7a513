#!/usr/bin/env python3
"""Writes the TorchScript fixtures of tests/models/test_scripted_depth.cc.

Each network is a known function of its input, so the test can compute what
ScriptedDepthNet::predict must return without trusting the code under test:

  affine.pt       depth = 1 + 10 * (mean over channels of the normalised input), [1, 1, h, w]
  half.pt         the same, average-pooled to half resolution, [1, h/2, w/2]
  size.pt         a constant map 1000 * h + w of the input's own size, [h, w]
  dict.pt         {"confidence": 0.5 everywhere, "depth": affine}
  tuple.pt        (a traced affine at [1, h, w], its input)
  classifier.pt   logits [1, 1000], not a depth map
  tokens.pt       a ViT encoder without its head: tokens [1, patches + 1, 768], not a depth map
  not_tensors.pt  (1, "depth"): no tensor at all
  nan.pt          NaN everywhere
  holes.pt        affine with +inf in the first column and NaN in the last row
  fixed_size.pt   affine that refuses any input but 518 x 518, like a traced export
  state_dict.pt   a torch.save'd state dict, not TorchScript

Usage: /usr/bin/python3 make_scripted_depth.py OUT_DIR
"""
import os
import sys
from typing import Dict, Tuple

import torch


def affine(x: torch.Tensor) -> torch.Tensor:
    return 1 + 10 * x.mean(dim=1, keepdim=True)


class Affine(torch.nn.Module):
    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return affine(x)


class Half(torch.nn.Module):
    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return torch.nn.functional.avg_pool2d(affine(x), 2)[0]


class Size(torch.nn.Module):
    def forward(self, x: torch.Tensor) -> torch.Tensor:
        h, w = x.shape[2], x.shape[3]
        return torch.full([h, w], float(1000 * h + w))


class AsDict(torch.nn.Module):
    def forward(self, x: torch.Tensor) -> Dict[str, torch.Tensor]:
        depth = affine(x)
        # The confidence comes first, so only the key can pick the depth.
        return {"confidence": torch.full_like(depth, 0.5), "depth": depth}


class AsTuple(torch.nn.Module):
    def forward(self, x: torch.Tensor) -> Tuple[torch.Tensor, torch.Tensor]:
        return affine(x)[0], x


class Classifier(torch.nn.Module):
    def __init__(self):
        super().__init__()
        self.fc = torch.nn.Linear(3, 1000)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.fc(x.mean(dim=(2, 3)))


class Tokens(torch.nn.Module):
    def forward(self, x: torch.Tensor) -> torch.Tensor:
        patches = (x.shape[2] // 14) * (x.shape[3] // 14)
        return torch.zeros(1, patches + 1, 768) + x.mean()


class NotTensors(torch.nn.Module):
    def forward(self, x: torch.Tensor) -> Tuple[int, str]:
        return 1, "depth"


class Nan(torch.nn.Module):
    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return torch.full_like(x[:, :1], float("nan"))


class Holes(torch.nn.Module):
    def forward(self, x: torch.Tensor) -> torch.Tensor:
        depth = affine(x)
        depth[:, :, :, 0] = float("inf")
        depth[:, :, -1, :] = float("nan")
        return depth


class FixedSize(torch.nn.Module):
    def forward(self, x: torch.Tensor) -> torch.Tensor:
        if x.shape[2] != 518 or x.shape[3] != 518:
            raise RuntimeError("this export only takes 518 x 518 inputs")
        return affine(x)


def main() -> None:
    out = sys.argv[1]
    os.makedirs(out, exist_ok=True)
    scripted = {
        "affine": Affine(),
        "half": Half(),
        "size": Size(),
        "dict": AsDict(),
        "classifier": Classifier(),
        "tokens": Tokens(),
        "not_tensors": NotTensors(),
        "nan": Nan(),
        "holes": Holes(),
        "fixed_size": FixedSize(),
    }
    for name, module in scripted.items():
        torch.jit.script(module.eval()).save(os.path.join(out, name + ".pt"))
    # Traced, as most published exports are; the trace keeps the input's size symbolic.
    traced = torch.jit.trace(AsTuple().eval(), torch.rand(1, 3, 28, 42))
    traced.save(os.path.join(out, "tuple.pt"))
    torch.save(Classifier().state_dict(), os.path.join(out, "state_dict.pt"))


if __name__ == "__main__":
    main()
