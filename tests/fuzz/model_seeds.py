"""Seeds for fuzz_model_file: archives as LibTorch writes them (a TorchScript
network, a state dict saved with torch.save) and one with zip64 records, the
layout LibTorch switches to for large files. Run by scripts/fuzz.sh with
Debian's python3-torch."""
import os
import sys
import zipfile

import torch

out = sys.argv[1]
os.makedirs(out, exist_ok=True)
torch.manual_seed(1)
net = torch.nn.Sequential(torch.nn.Conv1d(2, 3, 4), torch.nn.ReLU(), torch.nn.Linear(5, 1))
torch.jit.save(torch.jit.script(net), os.path.join(out, "scripted.pt"))
torch.save(net.state_dict(), os.path.join(out, "state_dict.pt"))
with zipfile.ZipFile(os.path.join(out, "zip64.pt"), "w", allowZip64=True) as z:
    with z.open("archive/data/0", "w", force_zip64=True) as f:
        f.write(bytes(range(256)))
    z.writestr("archive/version", "3\n")
    z.writestr("archive/code/m.py", "def forward(x):\n  return x\n" * 8,
               compress_type=zipfile.ZIP_DEFLATED)
