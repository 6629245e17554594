#!/usr/bin/env python3
"""compare.py OLD NEW: each bake folder of run.sh, file by file: lightmap pages, scene.glb,
illuminance.csv and preview.png byte for byte; report.json with its timings, memory figures and the
time-thinned tail of its convergence series left out. Exits 1 on any difference."""
import json, sys, os, re
base, new = sys.argv[1], sys.argv[2]
TIMING = re.compile(r'(_s$|^t_s$|seconds|elapsed|rss|wall|time|phases|date|rays_per|_ms$|peak|memory|resident)', re.I)
def strip(o):
    if isinstance(o, dict):
        return {k: strip(v) for k, v in o.items() if not TIMING.search(k)}
    if isinstance(o, list):
        return [strip(v) for v in o]
    return o
bad = 0
for name in sorted(d for d in os.listdir(base) if os.path.isdir(os.path.join(base, d))):
    b, n = os.path.join(base, name), os.path.join(new, name)
    if name == "inputs": continue
    if not os.path.isdir(n):
        print(f'{name}: missing in new'); bad += 1; continue
    files = []
    for root, _, fs in os.walk(b):
        for f in fs: files.append(os.path.relpath(os.path.join(root, f), b))
    diffs = []
    for f in sorted(files):
        if f.endswith('.sqlite') or f.endswith('-wal') or f.endswith('-shm') or f in ('store.bin', 'progress.json', 'resume.json', 'bake.json', 'convergence.svg', 'illuminance_series.csv'):
            continue
        pb, pn = os.path.join(b, f), os.path.join(n, f)
        if not os.path.exists(pn): diffs.append(f + ' missing'); continue
        if f == 'report.json':
            jb, jn = strip(json.load(open(pb))), strip(json.load(open(pn)))
            # The series is thinned by time after its first 64 shots: those and the last point.
            for j in (jb, jn):
                if isinstance(j.get('convergence'), list) and j['convergence']:
                    j['convergence'] = j['convergence'][:64] + [j['convergence'][-1]]
            if jb != jn:
                keys = [k for k in set(jb) | set(jn) if jb.get(k) != jn.get(k)]
                diffs.append(f'report.json differs in {keys}')
                for k in keys:
                    if isinstance(jb.get(k), dict):
                        sub = [kk for kk in set(jb[k]) | set(jn.get(k, {})) if jb[k].get(kk) != jn.get(k, {}).get(kk)]
                        diffs.append(f'   {k}: {sub}')
            continue
        if open(pb, 'rb').read() != open(pn, 'rb').read(): diffs.append(f + ' differs')
    print(f'{name}: ' + ('identical (' + str(len(files)) + ' files)' if not diffs else '; '.join(diffs)))
    bad += bool(diffs)
sys.exit(1 if bad else 0)
