#!/usr/bin/env python3
"""Along-track pull of the refinement's plane observations at the TRUE poses (a diagnostic).

Usage: scripts/dev/plane_bias_probe.py RUN [--voxel 0.5] [--lidar-origin 0.6,0,0.4]

RUN must hold odometry/features.bin (the odometry's plane clusters, IMU frame at each frame's end)
and truth/trajectory.tum (a simulated run). Every plane cluster is moved into the world with the
true pose of its frame and grouped as metroloc-refine groups them (the world voxel of its
centroid); each group's plane is fitted to the merged clusters. If the observations were
unbiased, each one's centroid would lie on its landmark's plane up to noise, whatever its range.
For every bin of |n.t| (the landmark normal against the keyframe's direction of travel) and of
along-track distance to the landmark, the script prints the along-track shift of the keyframes
that those observations alone ask for: positive is towards the landmark (the run shrinks),
also as a percentage of the range. Used to find the 0.17 % along-track shrink (docs/REFINE.md).
"""
import argparse
import numpy as np
from scipy.spatial.transform import Rotation, Slerp

REC = np.dtype([('kind', 'u1'), ('res', 'u1', 3), ('key', 'i4', 3), ('n', 'f8'), ('sum', 'f8', 3),
                ('so', 'f8', 6), ('no', 'f8', 6), ('age', 'f8')])
HDR = np.dtype([('t', 'f8'), ('f', 'u4'), ('c', 'u4'), ('v', 'f8', 3), ('bg', 'f8', 3)])


def read_features(path):
    raw = open(path, 'rb').read()
    if raw[:8] != b'MLFEAT2\0':
        raise SystemExit(f"{path}: not a features.bin of this layout (magic MLFEAT2; rerun the odometry)")
    off, frames = 8, []
    while off < len(raw):
        h = np.frombuffer(raw, HDR, 1, off)[0]
        off += HDR.itemsize
        frames.append((h['t'], np.frombuffer(raw, REC, int(h['c']), off)))
        off += REC.itemsize * int(h['c'])
    return frames


def sym(u):
    return np.stack([u[:, [0, 1, 2]], u[:, [1, 3, 4]], u[:, [2, 4, 5]]], 1)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('run')
    ap.add_argument('--voxel', type=float, default=0.5)
    ap.add_argument('--lidar-origin', default='0.6,0,0.4', help='LiDAR origin in the IMU frame, m')
    a = ap.parse_args()
    lidar = np.array([float(x) for x in a.lidar_origin.split(',')])
    frames = read_features(a.run + '/odometry/features.bin')
    tr = np.loadtxt(a.run + '/truth/trajectory.tum')
    slerp = Slerp(tr[:, 0], Rotation.from_quat(tr[:, 4:8]))
    t_kf = np.array([f[0] for f in frames])
    R_kf = slerp(np.clip(t_kf, tr[0, 0], tr[-1, 0])).as_matrix()
    p_kf = np.stack([np.interp(t_kf, tr[:, 0], tr[:, j]) for j in (1, 2, 3)], 1)
    travel = np.gradient(p_kf, axis=0)
    travel /= np.linalg.norm(travel, axis=1)[:, None] + 1e-12
    K, N, S, SO, NO = [], [], [], [], []
    for k, (_, r) in enumerate(frames):
        pl = r[r['kind'] == 0]
        if len(pl) == 0:
            continue
        R, p, n = R_kf[k], p_kf[k], pl['n']
        Rs = pl['sum'] @ R.T
        so = np.einsum('ij,njk,lk->nil', R, sym(pl['so']), R)
        S.append(Rs + n[:, None] * p)
        SO.append(so + np.einsum('ni,j->nij', Rs, p) + np.einsum('i,nj->nij', p, Rs) + n[:, None, None] * np.outer(p, p))
        NO.append(np.einsum('ij,njk,lk->nil', R, sym(pl['no']), R))
        K += [k] * len(pl)
        N.append(n)
    K, N, S, SO, NO = np.array(K), np.concatenate(N), np.concatenate(S), np.concatenate(SO), np.concatenate(NO)
    mu = S / N[:, None]
    origin = p_kf[K] + np.einsum('nij,j->ni', R_kf[K], lidar)
    _, gid = np.unique(np.floor(mu / a.voxel).astype(np.int64), axis=0, return_inverse=True)
    gid = gid.ravel()
    G = gid.max() + 1
    gn = np.bincount(gid, N, G)
    gs = np.zeros((G, 3)); np.add.at(gs, gid, S)
    gso = np.zeros((G, 3, 3)); np.add.at(gso, gid, SO)
    gno = np.zeros((G, 3, 3)); np.add.at(gno, gid, NO)
    gm = gs / gn[:, None]
    w, v = np.linalg.eigh(gso / gn[:, None, None] - np.einsum('ni,nj->nij', gm, gm) - gno / gn[:, None, None])
    used = ((np.bincount(gid, minlength=G) >= 3) & (np.sqrt(np.maximum(w[:, 0], 0)) < 0.04)
            & (np.sqrt(np.maximum(w[:, 1], 0)) > 0.05))[gid]
    n_o = v[gid, :, 0]
    res = np.einsum('ni,ni->n', n_o, mu - gm[gid])
    nt = np.einsum('ni,ni->n', n_o, travel[K])
    ahead = np.einsum('ni,ni->n', gm[gid] - origin, travel[K])
    rng = np.linalg.norm(mu - origin, axis=1)
    wt = np.minimum(N, 20)
    pull = -wt * res * nt * np.sign(ahead)  # descent on the keyframe's along-track position, towards the landmark
    print(f"{a.run}: {len(K)} plane observations, {G} landmarks, {used.sum()} observations used")
    print("|n.t| bin   range bin   observations   shift towards the landmark   % of range")
    for lo, hi in [(0, 0.1), (0.1, 0.9), (0.9, 1.01)]:
        for r0, r1 in [(0, 4), (4, 6), (6, 8), (8, 10), (10, 15), (15, 20), (20, 30), (30, 60)]:
            s = used & (np.abs(nt) >= lo) & (np.abs(nt) < hi) & (rng >= r0) & (rng < r1)
            info = np.sum(wt[s] * nt[s] ** 2)
            if s.sum() < 20 or info <= 0:
                continue
            shift = pull[s].sum() / info
            print(f"{lo:.1f}-{hi:.1f}     {r0:3d}-{r1:3d} m    {s.sum():9d}      {shift:+.4f} m               {100 * shift / ((r0 + r1) / 2):+.3f} %")


if __name__ == '__main__':
    main()
