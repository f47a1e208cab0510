#!/usr/bin/python3
"""Where a recovered field's error lies on a regbench phantom (bench/RESULTS.md, "Why the phantom error
stays near 0.9 voxel"): error by depth below the body surface, its large-scale share (Gaussian-smoothed
error, sigma 6 voxels), its affine part (least squares in the mask) and that part's rotation, and the mean
|fixed - moving(T(x))| in the mask (trilinear) for the true field and for each field given.
usage: phantom_error.py DATADIR FIELD.mha [FIELD.mha ...]   (DATADIR from the kit's gen_phantom.py;
needs /usr/bin/python3 with python3-numpy and python3-scipy; ../shared beside the repo)"""
import os, sys
import numpy as np
from scipy import ndimage
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "../../../shared/bench/regbench"))
from mhaio import read_mha


def rd(path):
    r = read_mha(path)
    return r[0] if isinstance(r, tuple) else r


data = sys.argv[1]
u = rd(f"{data}/u_true.mha")
m = rd(f"{data}/mask_fixed.mha").astype(bool)
fixed, moving = rd(f"{data}/fixed.mha"), rd(f"{data}/moving.mha")
kk, jj, ii = np.meshgrid(*(np.arange(n) for n in m.shape), indexing="ij")
depth = ndimage.distance_transform_edt(m)
X = np.stack([ii[m], jj[m], kk[m], np.ones(m.sum())], -1).astype(float)


def sad(field):
    w = ndimage.map_coordinates(moving, [kk + field[..., 2], jj + field[..., 1], ii + field[..., 0]], order=1, mode="nearest")
    return np.abs(fixed - w)[m].mean()


print(f"true field: mean |fixed - moving(T(x))| in the mask {sad(u):.3f}")
for path in sys.argv[2:]:
    f = rd(path)
    e = f - u
    n = np.linalg.norm(e, axis=-1)
    smooth = np.stack([ndimage.gaussian_filter(e[..., c], 6) for c in range(3)], -1)
    coef, *_ = np.linalg.lstsq(X, e[m], rcond=None)
    rest = e[m] - X @ coef
    print(f"{path}: mean error {n[m].mean():.3f}, smoothed (sigma 6) {np.linalg.norm(smooth, axis=-1)[m].mean():.3f}, "
          f"affine part {np.linalg.norm(X @ coef, axis=-1).mean():.3f}, without it {np.linalg.norm(rest, axis=-1).mean():.3f}, "
          f"mean |fixed - moving(T(x))| {sad(f):.3f}")
    w = (coef[:3].T - coef[:3]) / 2  # the affine part's antisymmetric gradient: its small rotation
    print(f"  affine part's rotation about x, y, z: {', '.join(f'{np.degrees(a):.3f}' for a in (w[2, 1], w[0, 2], w[1, 0]))} deg")
    for lo, hi in [(0, 2), (2, 4), (4, 8), (8, 16), (16, 32), (32, np.inf)]:
        s = m & (depth > lo) & (depth <= hi)
        if s.any():
            print(f"  depth {lo}-{hi} voxels: {s.sum()} voxels, mean error {n[s].mean():.3f}")
