"""An independent reimplementation, in numpy and scipy, of the trajectory metrics metroloc-evaluate
computes: evo's association, Umeyama alignment, APE and RPE (github.com/MichaelGrupp/evo, the
definitions in evo.core.sync, geometry, filters and metrics), and the KITTI odometry devkit's drift
(evaluate_odometry.cpp). Written from those definitions, not from metroloc's C++, and deliberately
by other means where there are several (brute-force association instead of a binary search, a
linear scan for segment ends, scipy for rotation angles, as evo itself uses), so that the two
agreeing is evidence. It reproduces evo's published APE for KITTI 00 ORB (1.303450 m, SE(3)).
"""
import numpy as np
from scipy.spatial.transform import Rotation


# --- files -------------------------------------------------------------------------------------

def _poses(R, t):
    T = np.tile(np.eye(4), (len(t), 1, 1))
    T[:, :3, :3] = R
    T[:, :3, 3] = t
    return T


def load_tum(path):
    m = np.loadtxt(path, comments="#", ndmin=2)
    q = m[:, 4:8]  # x y z w
    q = q / np.linalg.norm(q, axis=1)[:, None]
    x, y, z, w = q.T
    # The rotation matrix of a unit quaternion, written out.
    R = np.empty((len(q), 3, 3))
    R[:, 0, 0] = 1 - 2 * (y * y + z * z)
    R[:, 0, 1] = 2 * (x * y - z * w)
    R[:, 0, 2] = 2 * (x * z + y * w)
    R[:, 1, 0] = 2 * (x * y + z * w)
    R[:, 1, 1] = 1 - 2 * (x * x + z * z)
    R[:, 1, 2] = 2 * (y * z - x * w)
    R[:, 2, 0] = 2 * (x * z - y * w)
    R[:, 2, 1] = 2 * (y * z + x * w)
    R[:, 2, 2] = 1 - 2 * (x * x + y * y)
    return m[:, 0], _poses(R, m[:, 1:4])


def load_kitti(path):
    m = np.loadtxt(path, comments="#", ndmin=2).reshape(-1, 3, 4)
    return None, _poses(m[:, :, :3], m[:, :, 3])


def load_euroc(path):
    m = np.loadtxt(path, delimiter=",", comments="#", ndmin=2)
    q = m[:, 4:8]  # w x y z
    tum_like = np.column_stack([m[:, 0] / 1e9, m[:, 1:4], q[:, 1:4], q[:, 0]])
    return load_tum_rows(tum_like)


def load_tum_rows(m):
    import tempfile, os
    fd, name = tempfile.mkstemp(suffix=".txt")
    os.close(fd)
    try:
        np.savetxt(name, m, fmt="%.17g")
        return load_tum(name)
    finally:
        os.remove(name)


LOADERS = {"tum": load_tum, "kitti": load_kitti, "euroc": load_euroc}


# --- association (evo.core.sync.associate_trajectories) -----------------------------------------

def associate(ref_t, est_t, max_diff):
    """Indices (ref, est): each stamp of the shorter (the estimate on a tie) to its argmin in the longer."""
    est_longer = len(est_t) > len(ref_t)
    short, long_ = (ref_t, est_t) if est_longer else (est_t, ref_t)
    i_short, i_long = [], []
    for start in range(0, len(short), 512):
        chunk = short[start:start + 512]
        diffs = np.abs(long_[None, :] - chunk[:, None])
        best = np.argmin(diffs, axis=1)
        ok = diffs[np.arange(len(chunk)), best] <= max_diff
        i_short.extend((start + np.nonzero(ok)[0]).tolist())
        i_long.extend(best[ok].tolist())
    return (i_short, i_long) if est_longer else (i_long, i_short)


# --- alignment (evo.core.geometry.umeyama_alignment) --------------------------------------------

def umeyama(x, y, with_scale):
    """x, y: 3 x n. Returns R, t, c with y ~ c R x + t."""
    n = x.shape[1]
    mx, my = x.mean(axis=1), y.mean(axis=1)
    sigma_x = np.sum((x - mx[:, None]) ** 2) / n
    cov = (y - my[:, None]) @ (x - mx[:, None]).T / n
    u, d, vt = np.linalg.svd(cov)
    s = np.eye(3)
    if np.linalg.det(u) * np.linalg.det(vt) < 0:
        s[2, 2] = -1
    R = u @ s @ vt
    c = np.trace(np.diag(d) @ s) / sigma_x if with_scale else 1.0
    return R, my - c * R @ mx, c


def aligned(ref, est, mode):
    if mode == "none":
        return est, (np.eye(3), np.zeros(3), 1.0)
    R, t, c = umeyama(est[:, :3, 3].T, ref[:, :3, 3].T, mode == "sim3")
    out = est.copy()
    out[:, :3, 3] = (c * (R @ est[:, :3, 3].T)).T + t
    out[:, :3, :3] = R @ est[:, :3, :3]
    return out, (R, t, c)


# --- metrics (evo.core.metrics, evo.core.filters) -----------------------------------------------

def stats(e):
    e = np.asarray(e, dtype=float)
    return {"rmse": float(np.sqrt(np.mean(e ** 2))), "mean": float(np.mean(e)), "median": float(np.median(e)),
            "std": float(np.std(e)), "min": float(np.min(e)), "max": float(np.max(e)),
            "sse": float(np.sum(e ** 2)), "pairs": int(e.size)}


def angle_deg(R):
    """evo's rotation angle: the norm of scipy's rotation vector."""
    return np.degrees(np.linalg.norm(Rotation.from_matrix(R).as_rotvec(), axis=-1))


def inv_se3(T):
    """Inverse through the transposed rotation (evo.core.lie_algebra.se3_inverse)."""
    out = np.tile(np.eye(4), (len(T), 1, 1))
    Rt = np.transpose(T[:, :3, :3], (0, 2, 1))
    out[:, :3, :3] = Rt
    out[:, :3, 3] = -np.einsum("nij,nj->ni", Rt, T[:, :3, 3])
    return out


def ape(ref, est, mode):
    est_a, _ = aligned(ref, est, mode)
    trans = np.linalg.norm(est_a[:, :3, 3] - ref[:, :3, 3], axis=1)
    E = inv_se3(est_a) @ ref
    return stats(trans), stats(angle_deg(E[:, :3, :3]))


def rpe_pairs(ref, delta, unit):
    if unit == "frames":
        ids = list(range(0, len(ref), int(delta)))
    else:
        steps = np.r_[0.0, np.linalg.norm(np.diff(ref[:, :3, 3], axis=0), axis=1)]
        ids, path = [], 0.0
        for i, step in enumerate(steps):
            path += step
            if path >= delta:
                ids.append(i)
                path = 0.0
    return list(zip(ids[:-1], ids[1:]))


def rpe(ref, est, delta, unit):
    pairs = rpe_pairs(ref, delta, unit)
    i = np.array([p[0] for p in pairs])
    j = np.array([p[1] for p in pairs])
    Q = inv_se3(ref[i]) @ ref[j]
    P = inv_se3(est[i]) @ est[j]
    E = inv_se3(Q) @ P
    return stats(np.linalg.norm(E[:, :3, 3], axis=1)), stats(angle_deg(E[:, :3, :3]))


# --- KITTI devkit drift ---------------------------------------------------------------------------

def kitti_drift(ref, est, lengths=(100, 200, 300, 400, 500, 600, 700, 800), step=10):
    dist = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(ref[:, :3, 3], axis=0), axis=1))]
    t_errs, r_errs = [], []
    for first in range(0, len(ref), step):
        for length in lengths:
            beyond = np.nonzero(dist[first:] > dist[first] + length)[0]
            if beyond.size == 0:
                continue
            last = first + beyond[0]
            d_ref = np.linalg.inv(ref[first]) @ ref[last]
            d_est = np.linalg.inv(est[first]) @ est[last]
            E = np.linalg.inv(d_est) @ d_ref
            a = np.arccos(max(min(0.5 * (np.trace(E[:3, :3]) - 1.0), 1.0), -1.0))
            t_errs.append(np.linalg.norm(E[:3, 3]) / length)
            r_errs.append(a / length)
    return {"segments": len(t_errs), "translation_percent": 100.0 * float(np.mean(t_errs)),
            "rotation_deg_per_m": float(np.degrees(np.mean(r_errs)))}


def evaluate(est_file, est_format, ref_file, ref_format, align="se3", delta=1, unit="frames", max_diff=0.01, drift=False):
    """The figures metroloc-evaluate prints, as a dict of the same shape (the parts compared)."""
    est_t, est = LOADERS[est_format](est_file)
    ref_t, ref = LOADERS[ref_format](ref_file)
    if est_t is not None and ref_t is not None:
        ri, ei = associate(ref_t, est_t, max_diff)
        ref, est = ref[ri], est[ei]
    out = {"pairs": len(ref)}
    out["ape"], out["ape_rotation_deg"] = ape(ref, est, align)
    out["rpe"], out["rpe_rotation_deg"] = rpe(ref, est, delta, unit)
    if drift:
        out["kitti_drift"] = kitti_drift(ref, est)
    return out
