"""Speed of the Python arrays API against the CLI's own benchmark (issue #28).

  python3 bench/python_matcher.py [--cli build/apps/sceneglue] [--keypoints 2048] [--pairs 4]

1. Overhead: Matcher(threads=T).match on random pairs (keypoints uniform in 640 x 480, descriptors
   uniform then L2-normalised, as `sceneglue bench matcher` draws them), median of 5 after a warm-up,
   against `sceneglue bench matcher --keypoints K --threads T --repeats 5` (same weights, precision).
2. Two Python threads, each Matcher(threads=1) matching N pairs, against one such thread matching 2N:
   the GIL is released during compute, so the ratio approaches 0.5 on two free cores.
Run with nothing else on the machine (pause a trainer with kill -STOP) and name the CPU with the figures.
"""
import argparse
import re
import statistics
import subprocess
import threading
import time

import numpy as np

import sceneglue


def random_features(rng, n, dim=128, width=640, height=480):
    d = rng.uniform(0, 1, size=(n, dim)).astype(np.float32)
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    return {"keypoints": np.stack([rng.uniform(0, width - 1, n), rng.uniform(0, height - 1, n)], 1).astype(np.float32),
            "descriptors": np.ascontiguousarray(d.T), "scores": rng.uniform(0, 1, n).astype(np.float32),
            "image_size": np.array([width, height])}


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--cli", default="build/apps/sceneglue")
    parser.add_argument("--keypoints", type=int, default=2048)
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--pairs", type=int, default=4, help="pairs per thread in the two-thread measurement")
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    f0, f1 = random_features(rng, args.keypoints), random_features(rng, args.keypoints)

    m = sceneglue.Matcher(threads=args.threads)
    m.match(f0, f1)  # warm-up
    times = []
    for _ in range(5):
        start = time.perf_counter()
        m.match(f0, f1)
        times.append(time.perf_counter() - start)
    python_ms = 1000 * statistics.median(times)
    out = subprocess.run([args.cli, "bench", "matcher", "--keypoints", str(args.keypoints), "--threads",
                          str(args.threads), "--repeats", "5", "--gemm-size", "0"],
                         capture_output=True, text=True, check=True).stdout
    found = re.search(r"median\D*([0-9.]+) ms", out)
    cli_ms = float(found.group(1)) if found else float("nan")
    print("overhead: Python %.1f ms vs sceneglue bench matcher %.1f ms (%+.1f%%), %d keypoints, %d threads"
          % (python_ms, cli_ms, 100 * (python_ms / cli_ms - 1), args.keypoints, args.threads))
    if not found:
        print("  (could not read the CLI's median from: %r)" % out[-500:])

    single = sceneglue.Matcher(threads=1)
    single.match(f0, f1)
    start = time.perf_counter()
    for _ in range(2 * args.pairs):
        single.match(f0, f1)
    one_thread = time.perf_counter() - start

    matchers = [sceneglue.Matcher(threads=1) for _ in range(2)]
    for x in matchers:
        x.match(f0, f1)

    def work(x):
        for _ in range(args.pairs):
            x.match(f0, f1)

    threads = [threading.Thread(target=work, args=(x,)) for x in matchers]
    start = time.perf_counter()
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    two_threads = time.perf_counter() - start
    print("two Python threads: %d pairs each in %.2f s vs one thread %d pairs in %.2f s: %.2fx"
          % (args.pairs, two_threads, 2 * args.pairs, one_thread, two_threads / one_thread))


if __name__ == "__main__":
    main()
