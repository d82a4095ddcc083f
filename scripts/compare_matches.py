#!/usr/bin/env python3
# Keypoint-level agreement of two matches.h5 files with the same pairs (docs/BENCHMARKS.md, engine rows):
#   /usr/bin/python3 scripts/compare_matches.py A.h5 B.h5   (needs python3-h5py, installed by scripts/setup.sh)
import h5py, sys, numpy as np
a, b = h5py.File(sys.argv[1]), h5py.File(sys.argv[2])
same = total = 0; worst = 0.0; n_pairs = 0
def walk(g, prefix=''):
    for k, v in g.items():
        if isinstance(v, h5py.Group):
            if 'matches0' in v: yield prefix + k, v
            else: yield from walk(v, prefix + k + '/')
for key, ga in walk(a):
    gb = b[key]
    m0, m1 = ga['matches0'][()], gb['matches0'][()]
    s0, s1 = ga['matching_scores0'][()], gb['matching_scores0'][()]
    same += (m0 == m1).sum(); total += m0.size; n_pairs += 1
    both = (m0 >= 0) & (m0 == m1)
    if both.any(): worst = max(worst, float(np.abs(s0[both] - s1[both]).max()))
print(f"{n_pairs} pairs: same match on {same}/{total} keypoints ({100*same/total:.2f}%), max score difference on shared matches {worst:.4f}")
