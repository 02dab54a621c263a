#!/usr/bin/env python3
"""Regenerates docs/PERFORMANCE.md from benchmark output, with the date and the machine.

    python3 tools/perf/make_performance_md.py [--build build] [--repetitions 5] [--skip-lipsync]
    python3 tools/perf/make_performance_md.py --from-json build/perf   # re-render saved runs

Runs build/bench/anima_bench (Google Benchmark, JSON), build/bench/bench_runtime (loading),
`anima compress --json` on the sample clips and build/bench/lipsync_accuracy --json, saves every
output under build/perf/ and writes the tables. Medians of the repetitions; the machine is noisy,
so compare ratios within one run rather than numbers across runs. Figures of other libraries
come from elsewhere and are cited where they are quoted (they are not measured by this script).
"""
import argparse
import datetime
import json
import os
import platform
import re
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

# Benchmark families: (title, regular expression over names, what the table shows, notes).
FAMILIES = [
    ("Per-character update: sample 3 clips, blend, local-to-model (100 characters, one core)",
     r"^BM_pipeline_(forward|random)/rig:./n:100/", ["characters_per_ms"],
     "rig 0 = pab (67 joints; walk, jog, crossarms), 1 = CesiumMan (19 joints, its clip x3); path 0 = "
     "kAuto, 1 = scalar reference, 2 = SSE2; raw 1 = the importer's clips through key cursors, else "
     "packed clips."),
    ("The animation controller (update + evaluate into SoA)", r"^BM_(controller_3tracks|mixer_controller)/",
     ["characters_per_ms"],
     "BM_controller_3tracks: 100 pab characters, walk and jog on the base layer and crossarms on an "
     "upper-body layer (mask from Spine), all synced; clips 0 packed, 1 compressed, 2 raw; l2m 1 adds "
     "local_to_model_soa. BM_mixer_controller: 3 tracks with a cross-fade running, AoS output."),
    ("The animation graph: 1,000 characters per frame", r"^BM_character_(graph|bare)_1000/",
     ["characters_per_ms", "clips_per_character"],
     "BM_character_graph_1000: each character an 8-state graph (idle, a 2D blend space of 5 clips, "
     "start, stop, two turns, jump, land) driven by its own stick pattern: parameters, advance, evaluate "
     "into SoA, local-to-model; root_motion 1 also adds up the root motion (what drives a capsule). "
     "BM_character_bare_1000: the clips the graph sampled, at the same times and weights (recorded from "
     "it), sampled, blended and put to model space without the graph. rig 0 = procedural humanoid "
     "(27 joints), 1 = pab (67 joints). Real time; threads over TBB. The overhead table below divides "
     "the two."),
    ("Levels of detail", r"^BM_lod_", ["us_per_mesh", "vertices", "triangles", "ms_per_frame", "characters_per_ms"],
     "BM_lod_skinning: mesh 0 = the procedural humanoid's body, 1 = CesiumMan; level 0 = the full mesh, 1 and 2 = "
     "meshoptimizer LODs of 1/2 and 1/4 of the triangles (borders locked, compacted), skinned (positions + normals, "
     "best path). BM_lod_update_rate_1000: 1,000 procedural characters walking, each updated every `every` frames "
     "(staggered) and the others interpolated between their last two updates; ik 1 = with foot locking (what a near "
     "character runs). One core, real time."),
    ("Stages and batches", r"^BM_pipeline_(stage|batch)/", ["characters_per_ms"],
     "pipeline_batch: 1,000 characters over TBB (threads 0 = all cores), real time."),
    ("Skinning (positions + normals)", r"^BM_skinning(_dq)?/", ["items_per_second"],
     "items = vertices. mode 0 = the scalar reference, 1 = best path, 2 = best + TBB, 3 = SSE2, 4 = AVX2; "
     "DQS scales 1 = a different uniform scale per bone, 2 = non-uniform scales (which kernel runs: "
     "runtime/skinning.h). Real time."),
    ("Compressed clips: decoding", r"^(compress_decode_(random|forward)|pipeline_compressed_(forward|random))/",
     ["characters_per_ms"],
     "clip 0 = pab walk, 1 = CMU 01_01; sampler 0 = compress::sample (AoS), 1 = sample_soa, 2 = its scalar "
     "path, 3 = sample_soa with the clip's decode plan (memory for speed). pipeline_compressed: 100 pab "
     "characters, 3 compressed clips + blend + local-to-model."),
    ("Inverse kinematics", r"^ik_", ["reached"], "ik_chain: reached = the share of solves that reached their target."),
    ("Physics", r"^(particles_|shapes_|ragdoll_)", [], ""),
    ("Headless rendering (llvmpipe)", r"^render_", ["fps"], ""),
]

COMPRESS_CLIPS = ["fbx/pab/walk.fbx", "fbx/pab/jog.fbx", "fbx/pab/crossarms.fbx", "bvh/01_01.bvh", "gltf/CesiumMan.gltf"]
# ACL 2.1 at default settings, as measured on this machine kind and quoted in issue 3 (filed
# 2026-12-13): its ratio divides the same raw size by its compressed_tracks buffer.
ACL_RATIOS = {"walk": 17.1, "jog": 15.5, "crossarms": 26.3, "01_01": 13.6}


def run(cmd, **kw):
    print("+", " ".join(cmd), file=sys.stderr)
    return subprocess.run(cmd, check=True, capture_output=True, text=True, **kw).stdout


def machine():
    model = "?"
    flags = ""
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name") and model == "?":
                model = line.split(":", 1)[1].strip()
            if line.startswith("flags") and not flags:
                flags = line
    except OSError:
        pass
    simd = [f for f in ("avx2", "fma", "avx512f", "avx512dq", "avx512vl") if re.search(r"\b%s\b" % f, flags)]
    return {"cpu": model, "cores": os.cpu_count(), "simd": " ".join(simd) or "baseline", "os": platform.platform(),
            "load": os.getloadavg()[0] if hasattr(os, "getloadavg") else None}


def run_all(build, out_dir, repetitions, skip_lipsync):
    os.makedirs(out_dir, exist_ok=True)
    env = dict(os.environ)
    env.setdefault("ANIMA_ASSETS_DIR", os.path.join(ROOT, "..", "shared", "assets"))
    info = machine()
    info["date"] = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    bench = os.path.join(build, "bench", "anima_bench")
    args = ["--benchmark_repetitions=%d" % repetitions, "--benchmark_min_time=0.2",
            "--benchmark_report_aggregates_only=true", "--benchmark_format=json"]
    open(os.path.join(out_dir, "anima_bench.json"), "w").write(run([bench] + args, env=env))
    open(os.path.join(out_dir, "bench_runtime.json"), "w").write(
        run([os.path.join(build, "bench", "bench_runtime")] + args, env=env))
    tool = os.path.join(build, "anima")
    results = []
    for rel in COMPRESS_CLIPS:
        path = os.path.join(env["ANIMA_ASSETS_DIR"], rel)
        if os.path.exists(path):
            out = json.loads(run([tool, "compress", path, "--json"], env=env))
            for c in (out["clips"] if isinstance(out, dict) and "clips" in out else out if isinstance(out, list) else [out]):
                c["file"] = rel
                results.append(c)
    json.dump(results, open(os.path.join(out_dir, "compress.json"), "w"), indent=1)
    if not skip_lipsync:
        out = run([os.path.join(build, "bench", "lipsync_accuracy"), "--set", "tuning,held-out,unseen", "--json"], env=env)
        start = out.find("{")
        open(os.path.join(out_dir, "lipsync.json"), "w").write(out[start:] if start >= 0 else out)
    info["load_after"] = os.getloadavg()[0] if hasattr(os, "getloadavg") else None
    info["compiler"] = compiler(build)
    json.dump(info, open(os.path.join(out_dir, "machine.json"), "w"), indent=1)


def compiler(build):
    try:
        cache = open(os.path.join(build, "CMakeCache.txt")).read()
        cxx = re.search(r"CMAKE_CXX_COMPILER:\w+=(.*)", cache).group(1)
        kind = re.search(r"CMAKE_BUILD_TYPE:\w+=(.*)", cache).group(1)
        version = subprocess.run([cxx, "--version"], capture_output=True, text=True).stdout.splitlines()[0]
        return "%s, %s" % (version, kind)
    except Exception:  # noqa: BLE001 - a missing cache only loses a line of the report
        return "?"


def fmt(v):
    if v is None:
        return "-"
    if v >= 1e9:
        return "%.2f G" % (v / 1e9)
    if v >= 1e6:
        return "%.1f M" % (v / 1e6)
    if v >= 1000:
        return "{:,.0f}".format(v)
    if v >= 10:
        return "%.1f" % v
    return "%.3g" % v


def time_text(b):
    unit = b.get("time_unit", "ns")
    t = b.get("real_time") if "/real_time" in b["name"] else b.get("cpu_time")
    scale = {"ns": 1, "us": 1e3, "ms": 1e6, "s": 1e9}[unit]
    ns = t * scale
    return "%.3g ms" % (ns / 1e6) if ns >= 1e6 else ("%.3g us" % (ns / 1e3) if ns >= 1e3 else "%.3g ns" % ns)


def medians(path):
    data = json.load(open(path))
    return [b for b in data.get("benchmarks", []) if b.get("aggregate_name") == "median"], data.get("context", {})


def family_table(benches, pattern, counters):
    rows = [b for b in benches if re.search(pattern, b["run_name"] if "run_name" in b else b["name"])]
    if not rows:
        return "(no benchmark ran: assets absent?)\n"
    head = "| benchmark | what | median |" + "".join(" %s |" % c.replace("_", " ") for c in counters) + "\n"
    head += "|---|---|---|" + "---|" * len(counters) + "\n"
    for b in rows:
        name = b.get("run_name", b["name"])
        head += "| `%s` | %s | %s | %s |\n" % (name, b.get("label", ""), time_text(b),
                                             " | ".join(fmt(b.get(c)) for c in counters)) if counters else \
            "| `%s` | %s | %s |\n" % (name, b.get("label", ""), time_text(b))
    return head


def graph_overhead(benches):
    """The graph's cost over the same sampling without it, per rig and thread count."""
    by = {}
    for b in benches:
        m = re.match(r"^BM_character_(graph|bare)_1000/rig:(\d)/threads:(\d)(?:/root_motion:(\d))?", b.get("run_name", b["name"]))
        if m:
            scale = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}[b.get("time_unit", "ns")]
            by[(m.group(1), m.group(2), m.group(3), m.group(4))] = b.get("real_time") * scale  # ms
    rows = []
    for rig, label in (("0", "procedural humanoid"), ("1", "pab")):
        for threads in ("1", "2"):
            bare = by.get(("bare", rig, threads, None))
            g0, g1 = by.get(("graph", rig, threads, "0")), by.get(("graph", rig, threads, "1"))
            if not (bare and g0 and g1):
                continue
            rows.append("| %s | %s | %.3f ms | %.3f ms (+%.0f%%) | %.3f ms (+%.0f%%) |" % (
                label, threads, bare, g0, 100.0 * (g0 / bare - 1.0), g1, 100.0 * (g1 / bare - 1.0)))
    if not rows:
        return []
    return ["### The graph's own overhead (same run)", "",
            "1,000 characters per frame, real time, medians. Target (issue 19): <= 1 ms on "
            "2 cores, overhead <= 25%.", "",
            "| rig | threads | without the graph | graph | graph + root motion |", "|---|---|---|---|---|"] + rows + [""]


def render(out_dir, target):
    info = json.load(open(os.path.join(out_dir, "machine.json")))
    benches, ctx = medians(os.path.join(out_dir, "anima_bench.json"))
    lines = ["# Performance", "",
             "Generated by `python3 tools/perf/make_performance_md.py` (it runs every benchmark below and",
             "rewrites this file; `--from-json build/perf` re-renders a saved run). Do not edit by hand:",
             "notes and the history of earlier measurements are in [PERFORMANCE_HISTORY.md](PERFORMANCE_HISTORY.md).",
             "",
             "Measured %s on %s (%s cores; %s), %s; load average %s before, %s after." % (
                 info["date"], info["cpu"], info["cores"], info["simd"], info.get("compiler", "?"),
                 "%.1f" % info["load"] if info.get("load") is not None else "?",
                 "%.1f" % info["load_after"] if info.get("load_after") is not None else "?"),
             "Medians of the repetitions (CPU time unless the name says real_time). The machine is shared and",
             "noisy: compare ratios within this run, not numbers across runs.", ""]
    for title, pattern, counters, note in FAMILIES:
        lines += ["## " + title, ""]
        if note:
            lines += [note, ""]
        lines += [family_table(benches, pattern, counters)]
        if pattern.startswith("^BM_character_"):
            lines += graph_overhead(benches)
    # Loading.
    lb, _ = medians(os.path.join(out_dir, "bench_runtime.json"))
    lines += ["## Runtime jobs and loading (bench_runtime)", "", family_table(lb, r".", [])]
    # Compression.
    comp_path = os.path.join(out_dir, "compress.json")
    if os.path.exists(comp_path):
        lines += ["## Compression (`anima compress FILE --json`, bound 0.01 cm by ACL's metric)", "",
                  "Ratio = ACL's raw size (joints x samples x 10 floats) over all the memory sampling keeps "
                  "resident per clip (`memory_bytes`: the block; nothing beside it), as ACL divides by its "
                  "compressed buffer. `context_bytes`: one instance's DecompressionContext (not counted, as ACL's "
                  "context is not). `decode_plan_bytes`: what the optional decode plan adds for faster decoding "
                  "(ratio with it in the next column). ACL 2.1's ratios at default settings were measured on this "
                  "machine kind and quoted in issue 3 (2026-12-13).", "",
                  "| clip | samples | memory bytes | ratio | ACL 2.1 | with decode plan | max / p99 error (cm) | context bytes | time |",
                  "|---|---|---|---|---|---|---|---|---|"]
        for c in json.load(open(comp_path)):
            key = "01_01" if "01_01" in c["file"] else c["clip"]
            plan = c.get("decode_plan_bytes", 0)
            with_plan = c["raw_bytes"] / (c["memory_bytes"] + plan) if plan else None
            lines.append("| %s `%s` | %d | %s | **%.2f:1** | %s | %s | %.5f / %.5f | %s | %.2f s |" % (
                c["file"], c["clip"], c["samples"], fmt(c["memory_bytes"]), c["ratio"],
                "%.1f:1" % ACL_RATIOS[key] if key in ACL_RATIOS else "-",
                "%.2f:1 (+%s bytes)" % (with_plan, fmt(plan)) if with_plan else "-", c["max_error_cm"],
                c["p99_error_cm"], fmt(c.get("context_bytes")), c["compression_s"]))
        lines.append("")
    # Lip-sync.
    lip_path = os.path.join(out_dir, "lipsync.json")
    if os.path.exists(lip_path):
        try:
            lip = json.load(open(lip_path))
            lines += ["## Lip-sync accuracy (`lipsync_accuracy --set tuning,held-out,unseen --json`)", "",
                      "espeak-ng speech scored against its own phone timings (9 shapes, 10 ms frames), without "
                      "espeak's letter-to-sound as a pronunciation variant. Constants were chosen on the tuning "
                      "half (and, before the split, on the whole corpus: docs/LIPSYNC.md); the held-out and "
                      "unseen figures are the ones to quote.", "",
                      "| set | utterances | with the transcript: accuracy / kappa / +-40 ms / closed lips | CPU per audio s "
                      "| audio alone: accuracy / kappa / +-40 ms / closed lips | CPU per audio s | constant-B floor |",
                      "|---|---|---|---|---|---|---|"]
            for name, st in lip.get("sets", {}).items():
                a, r = st["with_transcript"], st["without_transcript"]
                lines.append("| %s | %d | %.3f / %.3f / %.3f / %.3f | %.3f | %.3f / %.3f / %.3f / %.3f | %.3f | %.3f |" % (
                    name, st["utterances"], a["accuracy"], a["kappa"], a["tolerant_accuracy"], a["closed_lips_hit"],
                    a["cpu_per_audio_s"], r["accuracy"], r["kappa"], r["tolerant_accuracy"], r["closed_lips_hit"],
                    r["cpu_per_audio_s"], a["floor_accuracy"]))
            lines.append("")
        except ValueError:
            lines += ["## Lip-sync accuracy", "", "(the saved output is not JSON: rerun)", ""]
    lines += ["## Other libraries (not measured by this script)", "",
              "| library | figure | where and when |", "|---|---|---|",
              "| ACL 2.1 | compression ratios above; a random 67-joint pose in about 0.5 us | issue 3's text "
              "(measured on this machine kind, default settings, 2026-12-13) |",
              "| ozz-animation 0.16.0 | 562 characters/ms forward, 183 random (pab, 100 characters, one core, "
              "-O3); SkinningJob 223 M vertices/s (SSE2), 244 (-march=native) | ../shared/tools/ozz-compare "
              "(README: 2026-12-22, medians of 30 interleaved samples) |", ""]
    open(target, "w").write("\n".join(lines))
    print("wrote", target, file=sys.stderr)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--out", default=os.path.join(ROOT, "docs", "PERFORMANCE.md"))
    ap.add_argument("--repetitions", type=int, default=5)
    ap.add_argument("--skip-lipsync", action="store_true", help="keep the saved lip-sync run (it takes minutes)")
    ap.add_argument("--from-json", metavar="DIR", help="render the runs saved in DIR instead of running")
    a = ap.parse_args()
    out_dir = a.from_json or os.path.join(a.build, "perf")
    if not a.from_json:
        run_all(a.build, out_dir, a.repetitions, a.skip_lipsync)
    render(out_dir, a.out)


if __name__ == "__main__":
    main()
