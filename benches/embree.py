#!/usr/bin/env python3
"""Embree's closest hit on the benchmark report's per-ray scenes and rays, through embreex.

Reads what `benches/report` exports (`benches/report/embree.rs` documents the files): one
directory per scene under DIR (or DIR itself), each with `triangles.npy` (float32 (n, 3, 3)),
`elements.npy` (int32 (n, 2): the crate's (object, element) of each triangle) and per ray set
`<set>_rays.npy` (float32 (m, 8): origin, direction, t_min, t_max), `<set>_ids.npy` (int32
(m, 4): the (object, element) the ray leaves, then that of the crate's `Bvh` hit; -1 for none)
and `<set>_t.npy` (float32 (m,): the `t` of that hit, infinity for a miss).

Per scene, one Embree scene of every triangle with the robust flag (`RTC_SCENE_FLAG_ROBUST`,
embreex's `EmbreeScene(robust=True)`), built once (its build is not timed). Per ray set:

- embreex's `run` starts every ray at tnear 0 and has no tnear argument, so a ray that leaves an
  element (the crate refuses that element; Embree has no skip) is started `--tnear` along its
  direction instead and its `tfar` shortened by as much; the offset is added back to Embree's
  `t` before comparing. Rays that leave nothing start where the crate's do.
- One untimed pass gives Embree's hits, compared with the crate's: a mismatch is another
  element, a `t` beyond a relative 1e-4, or a hit against a miss (counted, not asserted).
- `--passes` timed passes of `run` (primitive ids only); the shortest counts. `run` is one
  sequential loop of `rtcIntersect1` (embreex 4.4), so the timing is single-threaded; the line
  gives the process's CPU time over the wall time of the timed passes to show it.

Prints one JSON object a line per (scene, set): scene, set, rays, hits, mismatches (element or
`t`), element_mismatches (element alone), ns_per_ray, best_s, tnear, robust, cpu_per_wall,
embree (its version).

    python3 benches/embree.py DIR [--passes N] [--tnear T]
"""

import argparse
import json
import os
import sys
import time

import numpy as np
from embreex import rtcore as rtc
from embreex import rtcore_scene as rtcs
from embreex.mesh_construction import TriangleMesh

# The start offset of the rays that leave an element, in metres along the (unit) direction: some
# tens of f32 ulps of the scenes' coordinates (metres), beyond the distance at which Embree's test
# finds the element left again from a start point rounded onto it, and short of the hits the
# crate finds just past the start where shards of the soup cross each other (a larger offset
# loses those; Embree's counterpart of the crate's skip would be a filter function, which
# embreex does not bind).
DEFAULT_TNEAR = 3e-6


def load(directory, name):
    return np.load(os.path.join(directory, name))


def scene_dirs(root):
    if os.path.exists(os.path.join(root, "triangles.npy")):
        return [root]
    return sorted(
        os.path.join(root, d)
        for d in os.listdir(root)
        if os.path.exists(os.path.join(root, d, "triangles.npy"))
    )


def ray_sets(directory):
    names = [f[: -len("_rays.npy")] for f in os.listdir(directory) if f.endswith("_rays.npy")]
    # The report's order: the first rays, then the refracted ones.
    return sorted(names, key=lambda s: (s != "first", s))


def compare(elements, primitive, t, reference_ids, reference_t):
    """The numbers of rays whose Embree hit (primitive index, t) is not the crate's (its
    (object, element) pairs `reference_ids`, -1 for a miss, at `reference_t`): in element or
    `t`, and in element alone (another element, or a hit against a miss); and Embree's hits."""
    hit = primitive >= 0
    reference_hit = reference_ids[:, 0] >= 0
    ids = np.full((len(primitive), 2), -1, dtype=np.int32)
    ids[hit] = elements[primitive[hit]]
    same_element = np.all(ids == reference_ids, axis=1)
    both = hit & reference_hit
    close = np.ones(len(primitive), dtype=bool)
    rt = reference_t[both].astype(np.float64)
    close[both] = np.abs(t[both].astype(np.float64) - rt) <= 1e-4 * np.abs(rt)
    same = (hit == reference_hit) & same_element
    return (
        int(np.count_nonzero(~(same & close))),
        int(np.count_nonzero(~same)),
        int(np.count_nonzero(hit)),
    )


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("dir")
    parser.add_argument("--passes", type=int, default=15)
    parser.add_argument("--tnear", type=float, default=DEFAULT_TNEAR)
    args = parser.parse_args()
    version = str(rtc.EmbreeDevice()).split(":")[-1].strip()
    for directory in scene_dirs(args.dir):
        triangles = np.ascontiguousarray(load(directory, "triangles.npy"), dtype=np.float32)
        elements = load(directory, "elements.npy")
        scene = rtcs.EmbreeScene(robust=True)
        TriangleMesh(scene, triangles)
        for set_name in ray_sets(directory):
            rays = load(directory, f"{set_name}_rays.npy")
            reference_ids = load(directory, f"{set_name}_ids.npy")
            reference_t = load(directory, f"{set_name}_t.npy")
            leaves = reference_ids[:, 0] >= 0
            tnear = np.where(leaves, np.float32(args.tnear), np.float32(0.0)).astype(np.float32)
            # The crate's t_min is 0 for these rays; a positive one would be added here too.
            tnear = np.maximum(tnear, rays[:, 6])
            origins = np.ascontiguousarray(rays[:, 0:3] + tnear[:, None] * rays[:, 3:6])
            directions = np.ascontiguousarray(rays[:, 3:6])
            tfar = (rays[:, 7] - tnear).astype(np.float32)
            # The first run also commits (builds) the scene, on every core: a pause lets the
            # build's worker threads go idle before the single-threaded passes are timed.
            committed = scene.is_committed
            out = scene.run(origins, directions, dists=tfar.copy(), output=True)
            if not committed:
                time.sleep(0.5)
            primitive = out["primID"]
            t = out["tfar"] + tnear
            mismatches, element_mismatches, hits = compare(
                elements, primitive, t, reference_ids[:, 2:4], reference_t
            )
            best = float("inf")
            cpu = wall = 0.0
            for _ in range(args.passes):
                dists = tfar.copy()
                c0, w0 = time.process_time(), time.perf_counter()
                ids = scene.run(origins, directions, dists=dists)
                w1, c1 = time.perf_counter(), time.process_time()
                best = min(best, w1 - w0)
                cpu += c1 - c0
                wall += w1 - w0
                assert np.array_equal(ids, primitive), "a timed pass's hits differ"
            print(
                json.dumps(
                    {
                        "scene": os.path.basename(os.path.normpath(directory)),
                        "set": set_name,
                        "rays": len(rays),
                        "hits": hits,
                        "mismatches": mismatches,
                        "element_mismatches": element_mismatches,
                        "ns_per_ray": best * 1e9 / len(rays),
                        "best_s": best,
                        "tnear": args.tnear,
                        "robust": True,
                        "cpu_per_wall": cpu / wall if wall > 0 else None,
                        "embree": version,
                    }
                ),
                flush=True,
            )
    return 0


if __name__ == "__main__":
    sys.exit(main())
