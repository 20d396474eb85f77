"""make_seeds.sh's HDF5 seed variants: cut copies and edited copies of a valid
file, written into a corpus folder. Imported by the script's h5py sections
(sys.path gets this folder)."""
import shutil

import h5py


def cut_copies(src, d, signature_only=False):
    """truncated-half.h5 and empty.h5 (and the 8-byte signature alone) in d."""
    data = open(src, "rb").read()
    open(f"{d}/truncated-half.h5", "wb").write(data[: len(data) // 2])
    if signature_only:
        open(f"{d}/signature-only.h5", "wb").write(data[:8])
    open(f"{d}/empty.h5", "wb").write(b"")


def variant(src, work, d, name, edit):
    """d/name: a copy of src with edit(h5py.File) applied (edited in work, so
    that a failing edit leaves nothing in the corpus)."""
    p = f"{work}/{name}"
    shutil.copy(src, p)
    with h5py.File(p, "r+") as f:
        edit(f)
    shutil.copy(p, f"{d}/{name}")
