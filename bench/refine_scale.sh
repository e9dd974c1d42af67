#!/bin/bash
# How the refinement's time and memory grow with the run's length: refines the first L metres of
# an odometry run (for each L given; the full run when L is "all") and prints keyframes, landmarks,
# wall time, solve and uncertainty time and peak RSS. The run is not copied: a folder per length
# links ingest/ and truth/ and holds the odometry's files cut at the first frame past L metres
# (frames.tum, diagnostics.json columns, features.bin frames).
# Usage: [REFINE_ARGS="--set refine.x=y"] bench/refine_scale.sh RUN BUILD L... (e.g. runs/exp3 build 1000 2000 all)
set -euo pipefail
run=$(readlink -f "${1:?usage: bench/refine_scale.sh RUN BUILD LENGTH_M...}"); build=$(readlink -f "${2:?build dir}"); shift 2
out=${TMPDIR:-/tmp}/refine_scale.$$
mkdir -p "$out"
trap 'rm -rf "$out"' EXIT
for L in "$@"; do
  d="$out/$L"
  mkdir -p "$d/odometry"
  for x in ingest truth input; do [ -e "$run/$x" ] && ln -s "$run/$x" "$d/$x"; done
  /usr/bin/python3 - "$run/odometry" "$d/odometry" "$L" <<'PY'
import json, os, struct, sys
import numpy as np
src, dst, L = sys.argv[1:4]
F = np.loadtxt(src + '/frames.tum')
s = np.concatenate([[0], np.cumsum(np.linalg.norm(np.diff(F[:, 1:4], axis=0), axis=1))])
n = len(F) if L == 'all' else int(np.searchsorted(s, float(L))) + 1
n = min(n, len(F))
with open(src + '/frames.tum') as f: lines = f.read().splitlines()
header = [l for l in lines if l.startswith('#')]
body = [l for l in lines if l and not l.startswith('#')]
open(dst + '/frames.tum', 'w').write('\n'.join(header + body[:n]) + '\n')
d = json.load(open(src + '/diagnostics.json'))
d['columns'] = {k: v[:n] for k, v in d['columns'].items()}
if isinstance(d.get('frames'), int): d['frames'] = n
json.dump(d, open(dst + '/diagnostics.json', 'w'))
raw = open(src + '/features.bin', 'rb').read()
off, REC = 8, 1 + 3 + 12 + 8 + 24 + 48 + 48
for _ in range(n):
    t, fl, c = struct.unpack_from('<dII', raw, off)
    off += 16 + REC * c
open(dst + '/features.bin', 'wb').write(raw[:off])
for x in ('georef.json', 'manifest.json'):
    os.symlink(os.path.realpath(src + '/' + x), dst + '/' + x)
print(f"{L}: {n} frames, {s[n - 1]:.0f} m")
PY
  /usr/bin/time -f "%e s wall, %M kB peak" -o "$d/time.txt" "$build/bin/metroloc-refine" --run "$d" --quiet ${REFINE_ARGS:-}
  /usr/bin/python3 - "$d" <<'PY'
import json, sys
d = sys.argv[1]
r = json.load(open(d + '/refine/report.json'))
t = open(d + '/time.txt').read().split()
print(f"  keyframes {r['keyframes']}, planes {r['landmarks']['planes']}, plane observations {r['landmarks']['plane_observations']}, "
      f"iterations {[x['iterations'] for x in r['rounds']]}; wall {t[0]} s, solve {r['time_s']['solve']:.0f} s, "
      f"uncertainty {r['time_s']['uncertainty']:.1f} s, peak {int(t[3]) / 1048576:.2f} GB")
u = json.load(open(d + '/refine/uncertainty.json'))
if u['available']:
    c = u['columns']
    print(f"  sigma at the last keyframe: along {c['sigma_along_m'][-1]:.3f} m, cross {c['sigma_cross_m'][-1]:.3f} m, "
          f"vertical {c['sigma_vertical_m'][-1]:.3f} m; largest along {max(c['sigma_along_m']):.3f} m")
PY
  rm -rf "$d"
done
