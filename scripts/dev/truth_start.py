#!/usr/bin/python3
"""truth_start.py SRC DST: a copy of run SRC whose odometry frames (pose and biases) are the truth,
in the odometry's ENU frame, for telling a refinement's optimum from its convergence: refine DST
and see where it goes from the truth (docs/REFINE.md). ingest/, truth/, input/ and the odometry's
features are linked, not copied."""
import json, os, subprocess, sys
import numpy as np
from scipy.spatial.transform import Rotation as R, Slerp
src, dst = sys.argv[1:3]
os.makedirs(dst + '/odometry', exist_ok=True)
for x in ['ingest', 'truth', 'input']:
    if not os.path.exists(dst + '/' + x): os.symlink(os.path.realpath(src + '/' + x), dst + '/' + x)
for x in ['features.bin', 'georef.json', 'manifest.json', 'rail_points.bin']:
    p = dst + '/odometry/' + x
    if not os.path.exists(p) and os.path.exists(src + '/odometry/' + x): os.symlink(os.path.realpath(src + '/odometry/' + x), p)
og = json.load(open(src + '/odometry/georef.json')); tg = json.load(open(src + '/truth/origin.json'))
out = subprocess.run(['CartConvert', '-l', str(og['lat_deg']), str(og['lon_deg']), str(og['h_m'])],
                     input='%r %r %r\n' % (tg['lat_deg'], tg['lon_deg'], tg['h_m']), capture_output=True, text=True, check=True).stdout
off = np.array([float(v) for v in out.split()[:3]])
T = np.loadtxt(src + '/truth/trajectory.tum'); F = np.loadtxt(src + '/odometry/frames.tum')
t = F[:, 0]
_, iu = np.unique(T[:, 0], return_index=True); T = T[iu]
p = np.stack([np.interp(t, T[:, 0], T[:, 1 + i]) for i in range(3)], 1) + off
q = Slerp(T[:, 0], R.from_quat(T[:, 4:8]))(t).as_quat()
np.savetxt(dst + '/odometry/frames.tum', np.hstack([t[:, None], p, q]), fmt='%.9f', header='timestamp tx ty tz qx qy qz qw')
B = np.loadtxt(src + '/truth/imu_biases.txt')
d = json.load(open(src + '/odometry/diagnostics.json'))
d['columns']['gyro_bias_rad_s'] = np.stack([np.interp(t, B[:, 0], B[:, 1 + i]) for i in range(3)], 1).tolist()
d['columns']['accel_bias_m_s2'] = np.stack([np.interp(t, B[:, 0], B[:, 4 + i]) for i in range(3)], 1).tolist()
json.dump(d, open(dst + '/odometry/diagnostics.json', 'w'))
print('offset truth->odometry ENU', off)
