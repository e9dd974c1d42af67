#!/usr/bin/python3
"""truth_deskew.py SRC DST: a copy of simulated run SRC whose LiDAR points are de-skewed with the TRUE
per-point poses to each frame's end, every point's time set to the frame's end, so that the odometry's
own de-skew becomes the identity (a diagnostic: run metroloc-odometry on DST, then truth_start.py, and
the refinement sees exactly de-skewed clusters; docs/REFINE.md, "The de-skew"). DST/ingest gets a new
lidar.bin and lidar_index.bin (as large as SRC's), its other files copied; input/ and truth/ are linked.
The truth trajectory is the IMU's (T_world_imu); T_imu_lidar comes from SRC/ingest/rig.yaml."""
import numpy as np, sys, os, shutil, yaml
from scipy.spatial.transform import Rotation as Rot, Slerp
src, dst = sys.argv[1], sys.argv[2]
os.makedirs(dst + '/ingest', exist_ok=True)
for d in ('input', 'truth'):
    if not os.path.exists(dst + '/' + d): os.symlink(os.path.abspath(src + '/' + d), dst + '/' + d)
for f in os.listdir(src + '/ingest'):
    if f not in ('lidar.bin', 'lidar_index.bin') and not os.path.exists(dst + '/ingest/' + f):
        shutil.copy(src + '/ingest/' + f, dst + '/ingest/' + f)
IDX = np.dtype([('t','f8'),('tb','f8'),('first','u8'),('cnt','u4'),('drop','u4'),('tmin','f4'),('tmax','f4'),('sweep','f4'),('r','u4')])
PT = np.dtype([('x','f4'),('y','f4'),('z','f4'),('i','f4'),('t','f4')])
rawidx = np.fromfile(src + '/ingest/lidar_index.bin', dtype=np.uint8)
idx = rawidx[32:].view(IDX).copy()
pts = np.memmap(src + '/ingest/lidar.bin', dtype=PT, mode='r', offset=32)
tr = np.loadtxt(src + '/truth/trajectory.tum')
_, iu = np.unique(tr[:, 0], return_index=True); tr = tr[iu]
t0 = tr[0, 0]
sl = Slerp(tr[:, 0] - t0, Rot.from_quat(tr[:, 4:8]))
ext = yaml.safe_load(open(src + '/ingest/rig.yaml'))['lidar']['T_imu_lidar']
R_il = Rot.from_quat(ext['rotation_xyzw']).as_matrix(); t_il = np.array(ext['translation_m'], dtype=float)
def pose(t):
    t = np.clip(t, tr[0, 0], tr[-1, 0])
    return sl(t - t0).as_matrix(), np.stack([np.interp(t, tr[:, 0], tr[:, j]) for j in (1, 2, 3)], 1)
out = open(dst + '/ingest/lidar.bin', 'wb')
with open(src + '/ingest/lidar.bin', 'rb') as f: out.write(f.read(32))
for k in range(len(idx)):
    e = idx[k]; P = np.array(pts[e['first']:e['first'] + e['cnt']])
    if len(P):
        tend = e['t'] + e['sweep']
        # per-point poses by interpolation between 101 samples over the sweep (as the odometry's de-skew);
        # point times in float64 (float32 + an epoch time would lose the sub-second part)
        ts = np.linspace(e['t'] + P['t'].min(), e['t'] + P['t'].max(), 101)
        Rs, ps = pose(ts)
        Re, pe = pose(np.array([tend]))
        u = (P['t'].astype(np.float64) + e['t'] - ts[0]) / max(ts[-1] - ts[0], 1e-9) * 100
        j = np.clip(u.astype(int), 0, 99); a = np.clip(u - j, 0, 1)[:, None]
        rv = Rot.from_matrix(np.einsum('ij,njk->nik', Re[0].T, Rs))  # R_end^T R(t)
        # slerp between samples j and j+1 of the relative rotation
        rel = rv.as_rotvec()
        Rj = Rot.from_rotvec(rel[j]); Rj1 = Rot.from_rotvec(rel[j + 1])
        Rrel = Rj * Rot.from_rotvec(a * (Rj.inv() * Rj1).as_rotvec())
        prel = ((1 - a) * ps[j] + a * ps[j + 1] - pe[0]) @ Re[0]  # R_end^T (p(t) - p_end)
        x = np.stack([P['x'], P['y'], P['z']], 1).astype(np.float64)
        xi = x @ R_il.T + t_il
        xe = Rrel.apply(xi) + prel          # IMU frame at the end
        xl = (xe - t_il) @ R_il            # LiDAR frame at the end
        P['x'], P['y'], P['z'] = xl[:, 0], xl[:, 1], xl[:, 2]
        P['t'] = e['sweep']
        idx['tmin'][k] = idx['tmax'][k] = e['sweep']
    out.write(P.tobytes())
    if k % 1000 == 0: print('frame', k, 'of', len(idx), flush=True)
out.close()
with open(dst + '/ingest/lidar_index.bin', 'wb') as f:
    f.write(rawidx[:32].tobytes()); f.write(idx.tobytes())
