#!/usr/bin/env python3
"""Which slow deformation of the TRUE trajectory the refinement's plane observations ask for (a diagnostic).

Usage: scripts/dev/mode_probe.py RUN [--voxel 0.5] [--max-range 8] [--lidar-origin 0.6,0,0.4]

The plane landmarks are grouped at the true poses (the world voxel of each cluster's centroid) and
held; the refinement's plane cost, with each landmark's plane at its best fit (BALM: the smallest
eigenvalue of the merged, weighted clusters: thickness and centroid terms, N capped at 20), is
evaluated for deformations of the true trajectory:
  yaw-bend    heading error growing by a rad per metre, the track bent with it;
  pitch-bend  the same in pitch;
  stretch     the track longer by a (relative);
  yaw-offset  every attitude turned by a rad about the vertical, positions kept.
For each, the cost's slope and curvature at the truth give the deformation the planes alone would
choose (a* = -g / h); a* is then split by the landmarks' kind (walls left and right, floor, roof,
lining) to show which observations ask for it. Unbiased observations give a* near 0 against its
own noise (the spread over landmark halves is printed).
"""
import argparse
import numpy as np
from scipy.spatial.transform import Rotation, Slerp
import importlib.util, os
spec = importlib.util.spec_from_file_location('pbp', os.path.join(os.path.dirname(__file__), 'plane_bias_probe.py'))
pbp = importlib.util.module_from_spec(spec); spec.loader.exec_module(pbp)


def rot(axis, ang):
    return Rotation.from_rotvec(axis * ang[:, None]).as_matrix()


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('run')
    ap.add_argument('--voxel', type=float, default=0.5)
    ap.add_argument('--max-range', type=float, default=8.0)
    ap.add_argument('--min-range', type=float, default=0.0)
    ap.add_argument('--lidar-origin', default='0.6,0,0.4')
    ap.add_argument('--sigma', type=float, default=0.03)
    ap.add_argument('--max-incidence', type=float, default=90.0, help='deg: observations seen more obliquely are dropped')
    a = ap.parse_args()
    lidar = np.array([float(x) for x in a.lidar_origin.split(',')])
    frames = pbp.read_features(a.run + '/odometry/features.bin')
    tr = np.loadtxt(a.run + '/truth/trajectory.tum')
    _, iu = np.unique(tr[:, 0], return_index=True); tr = tr[iu]
    slerp = Slerp(tr[:, 0], Rotation.from_quat(tr[:, 4:8]))
    t_all = np.array([f[0] for f in frames])
    p_all = np.stack([np.interp(t_all, tr[:, 0], tr[:, j]) for j in (1, 2, 3)], 1)
    keep, last = [], None
    for k in range(len(frames)):  # keyframes as the refinement picks them (0.3 m, 1 s)
        if last is None or np.linalg.norm(p_all[k] - p_all[last]) >= 0.3 or t_all[k] - t_all[last] >= 1.0:
            keep.append(k); last = k
    keep = np.array(keep)
    t_kf, p_kf = t_all[keep], p_all[keep]
    R_kf = slerp(np.clip(t_kf, tr[0, 0], tr[-1, 0])).as_matrix()
    dp = np.diff(p_kf, axis=0)
    s = np.concatenate([[0], np.cumsum(np.linalg.norm(dp, axis=1))])
    K, N, MU, C = [], [], [], []
    for i, k in enumerate(keep):
        pl = frames[k][1]; pl = pl[pl['kind'] == 0]
        pl = pl[pl['n'] >= 3]
        if len(pl) == 0: continue
        n = pl['n']; mu = pl['sum'] / n[:, None]
        cov = pbp.sym(pl['so']) / n[:, None, None] - np.einsum('ni,nj->nij', mu, mu) - pbp.sym(pl['no']) / n[:, None, None]
        K += [i] * len(pl); N.append(n); MU.append(mu); C.append(cov)
    K, N, MU, C = np.array(K), np.concatenate(N), np.concatenate(MU), np.concatenate(C)
    W = np.minimum(N, 20.0)

    def world(R, p):
        mu = np.einsum('nij,nj->ni', R[K], MU) + p[K]
        return mu, np.einsum('nij,njk,nlk->nil', R[K], C, R[K])

    mu0, _ = world(R_kf, p_kf)
    origin = p_kf[K] + np.einsum('nij,j->ni', R_kf[K], lidar)
    rng = np.linalg.norm(mu0 - origin, axis=1)
    near = rng <= a.max_range if a.max_range > 0 else np.ones(len(K), bool)
    near &= rng >= a.min_range
    # Incidence: the ray from the LiDAR to the cluster's centroid against the cluster's own normal (IMU frame).
    ray = MU - lidar; ray /= np.linalg.norm(ray, axis=1)[:, None]
    own_n = np.linalg.eigh(C)[1][:, :, 0]
    inc = np.degrees(np.arccos(np.clip(np.abs(np.einsum('ni,ni->n', ray, own_n)), 0, 1)))
    near &= inc <= a.max_incidence
    _, gid = np.unique(np.floor(mu0 / a.voxel).astype(np.int64), axis=0, return_inverse=True)
    gid = gid.ravel(); G = gid.max() + 1
    cnt = np.bincount(gid[near], minlength=G)
    ok = cnt >= 3
    sel = near & ok[gid]
    K2, W2, g2 = K[sel], W[sel], gid[sel]

    def cost(R, p, per_landmark=False):
        mu, cw = world(R, p)
        mu, cw = mu[sel], cw[sel]
        ws = np.bincount(g2, W2, G)
        m = np.zeros((G, 3)); np.add.at(m, g2, W2[:, None] * mu); m /= np.maximum(ws, 1e-9)[:, None]
        d = mu - m[g2]
        M = np.zeros((G, 3, 3)); np.add.at(M, g2, W2[:, None, None] * (cw + np.einsum('ni,nj->nij', d, d)))
        lam = np.linalg.eigvalsh(M[ok])[:, 0] / a.sigma ** 2
        return lam if per_landmark else lam.sum()

    mu_ok, _ = world(R_kf, p_kf)
    # Landmark kinds by their normal in a track frame at the nearest keyframe.
    Mfull = np.zeros((G, 3, 3)); mw = np.bincount(g2, W2, G)
    m0 = np.zeros((G, 3)); np.add.at(m0, g2, W2[:, None] * mu_ok[sel]); m0 /= np.maximum(mw, 1e-9)[:, None]
    d0 = mu_ok[sel] - m0[g2]
    _, cw0 = world(R_kf, p_kf)
    np.add.at(Mfull, g2, W2[:, None, None] * (cw0[sel] + np.einsum('ni,nj->nij', d0, d0)))
    nrm = np.linalg.eigh(Mfull[ok])[1][:, :, 0]
    kf_of = np.zeros(G, int); kf_of[g2] = K2
    kf_l = kf_of[ok]
    fwd = np.gradient(p_kf, axis=0); fwd[:, 2] = 0; fwd /= np.linalg.norm(fwd, axis=1)[:, None] + 1e-12
    left = np.stack([-fwd[:, 1], fwd[:, 0], np.zeros(len(fwd))], 1)
    rel = m0[ok] - p_kf[kf_l]
    side = np.einsum('ni,ni->n', rel, left[kf_l]); nz = nrm[:, 2]
    kind = np.where(np.abs(nz) > 0.9, np.where(rel[:, 2] > 0, 'roof', 'floor'),
                    np.where(np.abs(nz) < 0.3, np.where(side > 0, 'wall-left', 'wall-right'), np.where(side > 0, 'lining-left', 'lining-right')))

    def mode(name, alpha):
        if name == 'stretch':
            return R_kf, p_kf[0] + np.vstack([np.zeros(3), np.cumsum((1 + alpha) * dp, axis=0)])
        if name == 'yaw-offset':
            return np.einsum('ij,njk->nik', rot(np.array([0, 0, 1.0]), np.array([alpha]))[0], R_kf), p_kf
        ang = alpha * s
        if name == 'yaw-bend':
            Rm = rot(np.array([0, 0, 1.0]), ang)
        else:  # pitch-bend: about each keyframe's left axis
            Rm = Rotation.from_rotvec(left * ang[:, None]).as_matrix()
        p = p_kf[0] + np.vstack([np.zeros(3), np.cumsum(np.einsum('nij,nj->ni', Rm[:-1], dp), axis=0)])
        return np.einsum('nij,njk->nik', Rm, R_kf), p

    print(f"{a.run}: {len(keep)} keyframes, {sel.sum()} plane observations within {a.max_range} m, {ok.sum()} landmarks, {s[-1]:.0f} m")
    print("mode         step        a* (planes alone)   a* by kind (share of the curvature h)")
    for name, eps in [('yaw-bend', 1e-6), ('pitch-bend', 1e-6), ('stretch', 1e-4), ('yaw-offset', 1e-4)]:
        cp, c0, cm = (cost(*mode(name, e), per_landmark=True) for e in (eps, 0.0, -eps))
        g = (cp - cm) / (2 * eps); h = (cp - 2 * c0 + cm) / eps ** 2
        star = -g.sum() / h.sum()
        # Halves of the landmarks (even / odd) as a noise gauge.
        idx = np.arange(len(g))
        halves = [-g[idx % 2 == j].sum() / h[idx % 2 == j].sum() for j in (0, 1)]
        parts = []
        for kname in ['wall-left', 'wall-right', 'lining-left', 'lining-right', 'floor', 'roof']:
            m = kind == kname
            if m.sum() < 20: continue
            parts.append(f"{kname} {-g[m].sum() / max(h[m].sum(), 1e-30):+.2e} ({h[m].sum() / h.sum():.2f})")
        print(f"{name:11s} {eps:8.0e}   {star:+.3e} (halves {halves[0]:+.2e} {halves[1]:+.2e})   " + ", ".join(parts))


if __name__ == '__main__':
    main()
