#!/usr/bin/env python3
"""The 2D-graph baseline of a simulated sequence, broken down by viewing condition (issue 5).

Reads only the sequence the simulator wrote (`graph2nav sim`): gt/objects.json, gt/relations.json,
gt/poses.txt, gt/frames.jsonl and psg/NNNNNN.json -- no pipeline run. It applies the rule of
`graph2nav eval`'s single-frame 2D baseline (src/eval/baselines.cpp, docs/RESULTS.md "2D graph"):
a true relation between two large objects is judged in every keyframe where both have at least
1024 true pixels; the keyframe is right when the top-scoring 2D relation between a segment of one
and a segment of the other carries the true predicate in the true direction (`beside` either
way); the baseline is the mean over relations of each relation's share of right keyframes. (eval
also drops objects out of view, which a relation with 1024-px keyframes never is.)

Besides that figure it prints the keyframe-pooled accuracy, the outcome of each judgement
(right / missed = an object has no segment / nolabel = both segmented, no relation between them /
wrongpred / wrongdir), accuracy by distance from the sensor to the pair's midpoint, by |cos θ|
(θ between the ray to the pair and the line joining the two centroids, the emulator's viewpoint
angle) and by the smaller object's true pixels, and how many keyframes each relation gets.

Usage: tools/baseline_2d_conditions.py [-v] [--max=K] SEQ_DIR [SEQ_DIR ...]
  -v        one line per relation
  --max=K   use only the first K keyframes (a quick tour is a prefix of the full tour)
"""
import collections
import json
import math
import sys

APPEAR_MIN_PIXELS = 1024  # sim::kAppearMinPixels, eval::EvalConfig::appear_min_pixels


def load(seq):
    objects = {o["instance"]: o for o in json.load(open(f"{seq}/gt/objects.json"))["objects"]}
    relations = json.load(open(f"{seq}/gt/relations.json"))["relations"]
    positions = []  # sensor position per keyframe, in gt/frames.jsonl order
    for line in open(f"{seq}/gt/poses.txt"):
        if line.startswith("#") or not line.strip():
            continue
        positions.append([float(x) for x in line.split()[1:4]])
    frames = [json.loads(line) for line in open(f"{seq}/gt/frames.jsonl")]
    return objects, relations, positions, frames


def judge(top, relation, has_segments):
    if top is None:
        return "nolabel" if has_segments else "missed"
    if top[2] != relation["predicate_id"]:
        return "wrongpred"
    if top[0] == relation["subject"] or relation["predicate"] == "beside":
        return "right"
    return "wrongdir"


def analyse(seq, verbose=False, max_frames=None):
    objects, relations, positions, frames = load(seq)
    if max_frames:
        frames = frames[:max_frames]
    relations = [r for r in relations
                 if objects[r["subject"]]["is_large"] and objects[r["object"]]["is_large"]]
    judgements = collections.defaultdict(list)  # relation -> [(outcome, dist, cos, px, kf)]
    for k, f in enumerate(frames):
        pixels = dict(zip(f["visible"], f["pixels"]))
        shown = [i for i, r in enumerate(relations)
                 if pixels.get(r["subject"], 0) >= APPEAR_MIN_PIXELS
                 and pixels.get(r["object"], 0) >= APPEAR_MIN_PIXELS]
        if not shown:
            continue
        psg = json.load(open(f"{seq}/psg/{f['frame']:06d}.json"))
        instance_of = f["segments"]
        out = [(instance_of[a], instance_of[b], p, s) for a, b, p, s in psg.get("relations", [])]
        segmented = collections.Counter(instance_of)
        eye = positions[k]
        for i in shown:
            r = relations[i]
            s, o = r["subject"], r["object"]
            top = None
            for rel in out:
                if (rel[0], rel[1]) in ((s, o), (o, s)) and (top is None or rel[3] > top[3]):
                    top = rel
            outcome = judge(top, r, segmented[s] > 0 and segmented[o] > 0)
            cs, co = objects[s]["centroid"], objects[o]["centroid"]
            mid = [(cs[j] + co[j]) / 2 for j in range(2)]
            line = [co[0] - cs[0], co[1] - cs[1]]
            ray = [mid[0] - eye[0], mid[1] - eye[1]]
            nl, nr = math.hypot(*line), math.hypot(*ray)
            cos = abs(line[0] * ray[0] + line[1] * ray[1]) / (nl * nr) if nl > 0.05 and nr > 0 else 0
            judgements[i].append((outcome, nr, cos, min(pixels[s], pixels[o]), k))

    rows = []
    for i, js in sorted(judgements.items()):
        r = relations[i]
        kfs = [j[4] for j in js]
        visits = 1 + sum(1 for a, b in zip(kfs, kfs[1:]) if b - a > 15)
        rows.append(dict(rel=r, n=len(js), acc=sum(j[0] == "right" for j in js) / len(js),
                         outcomes=collections.Counter(j[0] for j in js),
                         dmin=min(j[1] for j in js), dmean=sum(j[1] for j in js) / len(js),
                         cos=sum(j[2] for j in js) / len(js), visits=visits))
    pooled = [j for js in judgements.values() for j in js]
    mean = sum(r["acc"] for r in rows) / len(rows) if rows else float("nan")
    right = sum(j[0] == "right" for j in pooled)
    print(f"{seq}: {len(frames)} keyframes, {len(rows)} co-observed relations, {len(pooled)} "
          f"judgements: baseline {100 * mean:.1f} % (mean per relation), "
          f"{100 * right / max(1, len(pooled)):.1f} % pooled over keyframes")
    print("  outcomes:", dict(collections.Counter(j[0] for j in pooled)))
    for name, key, edges in (("distance m", 1, [0, 5, 8, 12, 16, 20, 30, 1e9]),
                             ("|cos θ|", 2, [0, 0.3, 0.6, 0.8, 0.9, 0.95, 1.01]),
                             ("min px", 3, [1024, 2000, 4000, 8000, 16000, 32000, 1e9])):
        parts = []
        for lo, hi in zip(edges, edges[1:]):
            b = [j for j in pooled if lo <= j[key] < hi]
            if b:
                acc = 100 * sum(j[0] == "right" for j in b) / len(b)
                parts.append(f"[{lo:g},{hi:g}) {len(b)}: {acc:.0f} %")
        print(f"  by {name}: " + "; ".join(parts))
    if rows:
        ns = sorted(r["n"] for r in rows)
        print(f"  keyframes per relation: median {ns[len(ns) // 2]}, min {ns[0]}, max {ns[-1]}")
        for lo, hi in ((1, 5), (5, 20), (20, 60), (60, 10**9)):
            a = [r["acc"] for r in rows if lo <= r["n"] < hi]
            if a:
                print(f"  relations with {lo}-{hi - 1 if hi < 10**9 else '...'} keyframes: "
                      f"{len(a)}, mean {100 * sum(a) / len(a):.1f} %")
        print("  predicates:", dict(collections.Counter(r["rel"]["predicate"] for r in rows)))
    if verbose:
        for row in rows:
            r = row["rel"]
            print(f"   {r['subject']:5d} {objects[r['subject']]['class']:>12s} {r['predicate']:>10s} "
                  f"{r['object']:5d} {objects[r['object']]['class']:>12s}: {row['n']:4d} kf, "
                  f"{100 * row['acc']:5.1f} %, {dict(row['outcomes'])}, distance min "
                  f"{row['dmin']:.1f} mean {row['dmean']:.1f} m, |cos| {row['cos']:.2f}, "
                  f"visits {row['visits']}")
    return mean, len(rows)


def main(argv):
    verbose = "-v" in argv
    max_frames = None
    dirs = []
    for a in argv:
        if a == "-v":
            continue
        if a.startswith("--max="):
            max_frames = int(a[len("--max="):])
        elif a.startswith("-"):
            sys.exit(f"baseline_2d_conditions.py: unknown option '{a}' (-v, --max=K)")
        else:
            dirs.append(a)
    if not dirs:
        sys.exit(__doc__)
    for d in dirs:
        analyse(d, verbose, max_frames)


if __name__ == "__main__":
    main(sys.argv[1:])
