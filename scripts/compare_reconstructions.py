#!/usr/bin/env python3
"""What a reconstruction's reprojection error is made of (docs/BENCHMARKS.md, issue #15's sacre_coeur rows).
Standard library only; models are COLMAP text models (`colmap model_converter --output_type TXT`).
  compare_reconstructions.py subset-db SRC.db DST.db BUDGET largest|random|stratified
      copy a COLMAP database keeping BUDGET keypoints (+ descriptors) per image: the largest SIFT scales
      (what `--keypoint-budget` keeps when the database has no scores), a uniform sample (seed 0), or
      the largest half plus a uniform sample of the rest
  compare_reconstructions.py by-scale DB MODEL_TXT     points binned by their largest observation scale
  compare_reconstructions.py by-cosine DB MODEL_TXT    points binned by the lowest descriptor cosine in the track
  compare_reconstructions.py residuals MODEL_A_TXT MODEL_B_TXT
      per-observation residuals (SIMPLE_RADIAL), on the observations both models use and on the rest
"""
import collections, math, random, shutil, sqlite3, struct, sys


def keypoint_scale(row, cols):  # sqrt |det A| of COLMAP's affine shape; the scale column of a similarity frame
    if cols >= 6:
        return abs(row[2] * row[5] - row[3] * row[4]) ** 0.5
    return row[2] if cols >= 3 else 0.0


def keypoint_scales(n, cols, data):  # one image's keypoints blob, as COLMAP stores it (float32 rows)
    return [keypoint_scale(struct.unpack_from('%df' % cols, data, 4 * cols * k), cols) for k in range(n)]


def read_keypoint_scales(db):
    return {image_id: keypoint_scales(n, cols, data)
            for image_id, n, cols, data in db.execute("SELECT image_id, rows, cols, data FROM keypoints")}


def subset_db(src, dst, budget, mode):
    budget = int(budget)
    shutil.copy(src, dst)
    db = sqlite3.connect(dst)
    for image_id, n, cols, data in db.execute("SELECT image_id, rows, cols, data FROM keypoints").fetchall():
        if n <= budget:
            continue
        dn, dcols, ddata = db.execute("SELECT rows, cols, data FROM descriptors WHERE image_id=?", (image_id,)).fetchone()
        if dn != n:
            sys.exit('%s: image %d has %d keypoints but %d descriptors' % (src, image_id, n, dn))
        scale = keypoint_scales(n, cols, data)
        by_scale = sorted(range(n), key=lambda k: -scale[k])
        rng = random.Random(0)  # per image: an image's sample does not depend on the others
        if mode == 'largest':
            keep = by_scale[:budget]
        elif mode == 'random':
            keep = rng.sample(range(n), budget)
        elif mode == 'stratified':
            keep = by_scale[:budget // 2] + rng.sample(by_scale[budget // 2:], budget - budget // 2)
        else:
            sys.exit('subset-db: unknown mode %r (largest, random, stratified)' % mode)
        keep.sort()
        db.execute("UPDATE keypoints SET rows=?, data=? WHERE image_id=?",
                   (budget, b''.join(data[4 * cols * k: 4 * cols * (k + 1)] for k in keep), image_id))
        db.execute("UPDATE descriptors SET rows=?, data=? WHERE image_id=?",
                   (budget, b''.join(ddata[dcols * k: dcols * (k + 1)] for k in keep), image_id))
    db.commit()


def read_tracks(model):  # point id -> [(image name, keypoint index, x, y)]
    tracks = collections.defaultdict(list)
    lines = [l for l in open(model + '/images.txt') if not l.startswith('#')]
    for header, points in zip(lines[0::2], lines[1::2]):
        name, v = header.split()[9], points.split()
        for k in range(len(v) // 3):
            point_id = int(v[3 * k + 2])
            if point_id >= 0:
                tracks[point_id].append((name, k, float(v[3 * k]), float(v[3 * k + 1])))
    return tracks


def read_point_errors(model):  # point id -> (mean reprojection error, track length)
    errors = {}
    for l in open(model + '/points3D.txt'):
        if not l.startswith('#'):
            f = l.split()
            errors[int(f[0])] = (float(f[7]), (len(f) - 8) // 2)
    return errors


def print_bins(title, edges, key_of_point, errors, descending=False):
    acc = collections.defaultdict(lambda: [0, 0.0, 0])
    for point_id, (err, track) in errors.items():
        key = key_of_point(point_id)
        b = next(i for i in range(len(edges) - 1) if edges[i] <= key < edges[i + 1])
        acc[b][0] += 1; acc[b][1] += err * track; acc[b][2] += track
    total = sum(a[0] for a in acc.values())
    print('%-16s %7s %7s  %s' % (title, 'points', 'share', 'mean error (observation-weighted)'))
    for b in sorted(acc, reverse=descending):
        a = acc[b]
        print('%6.2f-%-9.2f %7d %6.1f%%  %.3f px' % (edges[b], min(edges[b + 1], 99), a[0], 100.0 * a[0] / total, a[1] / a[2]))
    print('%-16s %7d          %.3f px' % ('all', total, sum(a[1] for a in acc.values()) / sum(a[2] for a in acc.values())))


def by_scale(db_path, model):
    db = sqlite3.connect(db_path)
    ids = {n: i for i, n in db.execute("SELECT image_id, name FROM images")}
    scales = read_keypoint_scales(db)
    tracks = read_tracks(model)
    print_bins('largest scale', [0, 1.0, 1.5, 2.0, 3.0, 4.0, 1e9],
               lambda p: max(scales[ids[name]][k] for name, k, _, _ in tracks[p]), read_point_errors(model))


def by_cosine(db_path, model):
    db = sqlite3.connect(db_path)
    ids = {n: i for i, n in db.execute("SELECT image_id, name FROM images")}
    descriptors = {i: (data, cols) for i, n, cols, data in db.execute("SELECT image_id, rows, cols, data FROM descriptors")}
    def unit(image_id, k):
        data, cols = descriptors[image_id]
        v = data[cols * k: cols * (k + 1)]
        norm = math.sqrt(sum(x * x for x in v)) or 1.0
        return [x / norm for x in v]
    tracks = read_tracks(model)
    def lowest_cosine(point_id):
        vs = [unit(ids[name], k) for name, k, _, _ in tracks[point_id]]
        return min(sum(a * b for a, b in zip(vs[i], vs[j])) for i in range(len(vs)) for j in range(i + 1, len(vs)))
    print_bins('lowest cosine', [0, 0.7, 0.8, 0.85, 0.9, 0.95, 1.01], lowest_cosine, read_point_errors(model), True)


def observation_residuals(model):  # (image name, x, y) -> pixel residual, SIMPLE_RADIAL cameras
    cameras = {}
    for l in open(model + '/cameras.txt'):
        if not l.startswith('#'):
            f = l.split()
            if f[1] != 'SIMPLE_RADIAL':
                sys.exit('%s/cameras.txt: camera %s is %s; only SIMPLE_RADIAL is handled' % (model, f[0], f[1]))
            cameras[int(f[0])] = [float(x) for x in f[4:8]]
    points = {}
    for l in open(model + '/points3D.txt'):
        if not l.startswith('#'):
            f = l.split()
            points[int(f[0])] = [float(x) for x in f[1:4]]
    residuals = {}
    lines = [l for l in open(model + '/images.txt') if not l.startswith('#')]
    for header, obs in zip(lines[0::2], lines[1::2]):
        f = header.split()
        w, x, y, z = (float(v) for v in f[1:5])
        cam_from_world_R = [[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]]
        t = [float(v) for v in f[5:8]]
        focal, cx, cy, k1 = cameras[int(f[8])]
        v = obs.split()
        for k in range(len(v) // 3):
            point_id = int(v[3 * k + 2])
            if point_id < 0:
                continue
            px, py = float(v[3 * k]), float(v[3 * k + 1])
            p_in_cam = [sum(cam_from_world_R[r][c] * points[point_id][c] for c in range(3)) + t[r] for r in range(3)]
            u, q = p_in_cam[0] / p_in_cam[2], p_in_cam[1] / p_in_cam[2]
            d = 1 + k1 * (u * u + q * q)
            residuals[(f[9], round(px, 2), round(py, 2))] = math.hypot(focal * u * d + cx - px, focal * q * d + cy - py)
    return residuals


def residuals(model_a, model_b):
    a, b = observation_residuals(model_a), observation_residuals(model_b)
    common = [o for o in a if o in b]
    only_a = [a[o] for o in a if o not in b]
    only_b = [b[o] for o in b if o not in a]
    mean = lambda xs: sum(xs) / max(len(xs), 1)
    edges = [0, 0.25, 0.5, 1.0, 1.5, 2.0, 3.0, 1e9]
    hist = lambda xs: ' '.join('%6.1f%%' % (100.0 * sum(1 for x in xs if lo <= x < hi) / max(len(xs), 1))
                               for lo, hi in zip(edges, edges[1:]))
    print('%-22s %6s %9s  %s' % ('observations', 'count', 'mean', ' '.join('%7s' % ('<%g' % hi) for hi in edges[1:-1])) + '   >=3')
    for label, xs in (('A, all', list(a.values())), ('B, all', list(b.values())), ('common, residual in A', [a[o] for o in common]),
                      ('common, residual in B', [b[o] for o in common]), ('A only', only_a), ('B only', only_b)):
        print('%-22s %6d %6.3f px  %s' % (label, len(xs), mean(xs), hist(xs)))


if __name__ == '__main__':
    commands = {'subset-db': (subset_db, 4), 'by-scale': (by_scale, 2), 'by-cosine': (by_cosine, 2), 'residuals': (residuals, 2)}
    if len(sys.argv) < 2 or sys.argv[1] not in commands or len(sys.argv) - 2 != commands[sys.argv[1]][1]:
        sys.exit(__doc__)
    commands[sys.argv[1]][0](*sys.argv[2:])
