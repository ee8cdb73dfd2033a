#!/usr/bin/env python3
"""Writes docs/benchmarks.md and docs/benchmarks.json from the results of scripts/bench.sh.

    python3 scripts/bench_page.py target/bench docs/benchmarks.md docs/benchmarks.json

Reads criterion's estimates (target/criterion/**/new/), the LFD comparison
(target/bench/lfd-baseline.json), the scaling example (target/bench/scaling.json) and the
/usr/bin/time records (target/bench/*.time). A figure whose source is missing is written as
"not measured", never guessed. Standard library only.
"""

import datetime
import json
import os
import platform
import subprocess
import sys
from pathlib import Path

BENCH_LFD = "cargo bench -p fame-lfd --bench lfd"
BENCH_PARTIAL = "cargo bench -p fame-func --bench partial"
BENCH_GENERATION = "cargo bench -p fame-evolve --bench generation"
BASELINE = "cargo run --release -p fame-lfd --example baseline -- target/bench/lfd-compare target/bench/lfd-baseline.json"
SCALING = "cargo run --release -p fame-evolve --example scaling -- --json target/bench/scaling.json"
PAPER_SIZE = "target/release/examples/unconstrained --max-offspring 80 --generations 1"
DEMO = "target/release/fame demo"
UNCAPPED = "target/release/fame evolve mixed4 --generations 1 --max-offspring 1000000 --no-gallery"
SHARDS_2X1 = "scripts/shards-bench.sh 2 1 RUN large17 --labels sitting,leaning --max-offspring 1000000"
SHARDS_1X2 = "scripts/shards-bench.sh 1 2 RUN large17 --labels sitting,leaning --max-offspring 1000000"
LARGE17_UNCAPPED = "target/release/fame evolve large17 --labels sitting,leaning --generations 1 --max-offspring 1000000 --no-gallery"
GROUPS = "cargo run --release -p fame-examples --example groups"


def criterion(root):
    """full_id -> {median_ns, low_ns, high_ns, elements}."""
    found = {}
    base = Path(root)
    if not base.is_dir():
        return found
    for bench in base.rglob("new/benchmark.json"):
        est = bench.parent / "estimates.json"
        if not est.is_file():
            continue
        meta = json.loads(bench.read_text())
        median = json.loads(est.read_text())["median"]
        elements = None
        tp = meta.get("throughput")
        if isinstance(tp, dict) and "Elements" in tp:
            elements = tp["Elements"]
        found[meta["full_id"]] = {
            "median_ns": median["point_estimate"],
            "low_ns": median["confidence_interval"]["lower_bound"],
            "high_ns": median["confidence_interval"]["upper_bound"],
            "elements": elements,
        }
    return found


def load_json(path):
    p = Path(path)
    return json.loads(p.read_text()) if p.is_file() else None


def load_time(path):
    """(seconds, peak MiB) from a `/usr/bin/time -f '%e %M'` record, or None."""
    p = Path(path)
    if not p.is_file():
        return None
    fields = p.read_text().split()
    try:
        return float(fields[-2]), float(fields[-1]) / 1024.0
    except (ValueError, IndexError):
        return None


def fmt_time(seconds):
    if seconds is None:
        return "not measured"
    if seconds >= 1.0:
        return f"{seconds:.2f} s"
    if seconds >= 1e-3:
        return f"{seconds * 1e3:.1f} ms"
    return f"{seconds * 1e6:.1f} µs"


def machine():
    def cmd(*args):
        try:
            return subprocess.run(args, capture_output=True, text=True, check=True).stdout.strip()
        except (OSError, subprocess.CalledProcessError):
            return "unknown"

    cpu, flags = "unknown", set()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name") and cpu == "unknown":
                cpu = line.split(":", 1)[1].strip()
            if line.startswith("flags") and not flags:
                flags = set(line.split(":", 1)[1].split())
    except OSError:
        pass
    # The LFD distance kernel fame-lfd picks at run time on this CPU (pulp's x86-v4 needs
    # these AVX-512 subsets, x86-v3 AVX2 with FMA, BMI1/2, LZCNT, MOVBE).
    if {"avx512f", "avx512bw", "avx512cd", "avx512dq", "avx512vl"} <= flags:
        simd = "AVX-512"
    elif {"avx2", "fma", "bmi1", "bmi2"} <= flags:
        simd = "AVX2"
    elif "sse2" in flags:
        simd = "SSE2"
    else:
        simd = "portable"
    dirty = cmd("git", "status", "--porcelain", "--untracked-files=no")
    return {
        "commit": cmd("git", "rev-parse", "--short=12", "HEAD") + (" (with uncommitted changes)" if dirty else ""),
        "date": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
        "cpu": cpu,
        "lfd_kernel": simd,
        "threads": os.cpu_count(),
        "rustc": cmd("rustc", "--version"),
        "os": platform.platform(),
    }


def main():
    results, md_path, json_path = sys.argv[1], sys.argv[2], sys.argv[3]
    crit = criterion("target/criterion")
    lfd = load_json(Path(results) / "lfd-baseline.json")
    scaling = load_json(Path(results) / "scaling.json")
    rows = []

    def row(section, figure, ours, baseline_name=None, baseline=None, command="", note="", kind="time"):
        ratio = None
        if kind == "time" and ours is not None and baseline is not None and ours > 0:
            ratio = baseline / ours
        rows.append({
            "section": section,
            "figure": figure,
            "ours": ours,
            "baseline": baseline_name,
            "baseline_value": baseline,
            "ratio": ratio,
            "command": command,
            "note": note,
            "kind": kind,
        })

    def crit_s(full_id, per=1):
        c = crit.get(full_id)
        if c is None:
            return None
        n = c["elements"] or per
        return c["median_ns"] * 1e-9 / n

    # LFD.
    s = "LFD (fame-lfd) against Chen's v1.8 program (lfd-baseline)"
    get = (lambda k: lfd.get(k)) if lfd else (lambda k: None)
    ms = lambda k: None if get(k) is None else get(k) * 1e-3
    us = lambda k: None if get(k) is None else get(k) * 1e-6
    meshes = f"{get('meshes')} meshes" if lfd else "58 meshes"
    row(s, f"descriptor per mesh, one thread against one Chen process, file reading and writing on both sides ({meshes})",
        ms("descriptor_ms_one_thread"), "3DAlignment, one process", ms("chen_descriptor_ms_one_process"), BASELINE)
    row(s, "descriptor per mesh, two threads against two Chen processes at once",
        ms("descriptor_ms_two_threads"), "3DAlignment, two processes", ms("chen_descriptor_ms_two_processes"), BASELINE)
    row(s, "distance per pair, in process, one thread (every ordered pair of the meshes)",
        us("distance_us_one_thread"), "MatchLF in one process (lfd-match-bench)", us("chen_match_us_in_process"), BASELINE)
    if lfd:
        row(s, "byte-identical descriptors", f"{get('identical_descriptors')} of {get('meshes')}", command=BASELINE, kind="count")
        row(s, "images with identical bytes", f"{get('identical_images_percent'):.2f} %", command=BASELINE, kind="count")
        row(s, "our distance on Chen's descriptors equals Chen's matrix", "every entry" if get("distance_agreement") else "NO", command=BASELINE, kind="count")
    s = "LFD (fame-lfd), criterion"
    row(s, "distance per pair, one thread (400 pairs of library shapes)", crit_s("distance/400_library_pairs", 400), command=BENCH_LFD + " -- distance/400")
    row(s, "descriptor of IKEA chair_agam_0005 (19,350 triangles; camera sets on all threads)", crit_s("descriptor/chair_agam_0005"), command=BENCH_LFD + " -- descriptor")
    row(s, "descriptor of library stool_agne_0007 (35k triangles; all threads)", crit_s("descriptor/stool_agne_0007"), command=BENCH_LFD + " -- descriptor")
    row(s, "distance matrix of 100 library shapes (4,950 pairs, all threads)", crit_s("matrix/100_library_shapes"), command=BENCH_LFD + " -- matrix")
    row(s, "farthest-point selection of half of 100 library shapes, capped distances", crit_s("farthest_point_half/100_library_shapes_capped"),
        "through the distance matrix", crit_s("farthest_point_half/100_library_shapes_via_matrix"), BENCH_LFD + " -- farthest_point")

    s = "Functionality (fame-func), one thread"
    row(s, "partial match, 10-part chair, own category, labels", crit_s("partial/partial_match_chair_10_parts_own_category"), command=BENCH_PARTIAL + " -- partial_match_chair")
    row(s, "partial match, 10-part chair, own category, predicted fields", crit_s("partial/partial_match_chair_10_parts_own_category_predicted"), command=BENCH_PARTIAL + " -- partial_match_chair")
    row(s, "partial match, 10-part chair, every category", crit_s("partial/partial_match_chair_10_parts_all_categories"),
        "the straightforward matcher (fame_func::baseline)", crit_s("partial/baseline_partial_match_chair_10_parts_all_categories"), BENCH_PARTIAL + " -- partial_match_chair")
    row(s, "functional fitness per offspring (valid mixed4 offspring, as a run scores them)", crit_s("fitness/mixed4_offspring_functional_fitness"), command=BENCH_GENERATION + " -- fitness")
    row(s, "parse and check the built-in knowledge base (KnowledgeBase::default_model, once per program)", crit_s("knowledge_base/default_model"), command=BENCH_PARTIAL + " -- knowledge_base")
    row(s, "load the knowledge base from its JSON file (KnowledgeBase::load)", crit_s("knowledge_base/load_file"), command=BENCH_PARTIAL + " -- knowledge_base")

    s = "Generations (fame-evolve)"
    row(s, "mixed4, 40 crossovers, crossovers and filters", crit_s("generation/mixed4_cap40_crossovers_and_filters"), command=BENCH_GENERATION + " -- generation")
    row(s, "mixed4, 40 crossovers, with beam-search scoring and LFD diversity", crit_s("generation/mixed4_cap40_beam_search_lfd"), command=BENCH_GENERATION + " -- generation")
    row(s, "large17, two labels, 100 crossovers, crossovers and filters", crit_s("generation/large17_two_labels_cap100_crossovers_and_filters"), command=BENCH_GENERATION + " -- generation")
    for name, figure, command in [
        ("paper-size", "one generation of mixed4 at the paper's size (80 crossovers), all threads", PAPER_SIZE),
        ("demo", "the demo: two generations, every crossover (the cap is not reached), gallery written, all threads", DEMO),
        ("uncapped", "one uncapped generation of mixed4 (every crossover), offspring written, all threads", UNCAPPED),
        ("large17-uncapped", "one uncapped generation of large17 with sitting and leaning required, offspring written, all threads", LARGE17_UNCAPPED),
    ]:
        t = load_time(Path(results) / f"{name}.time")
        row(s, figure + ": wall time", t and t[0], command=command + " (under /usr/bin/time)")
        row(s, figure + ": peak memory", None if t is None else f"{t[1]:.0f} MiB", command=command + " (under /usr/bin/time)", kind="count")

    one = load_time(Path(results) / "large17-uncapped.time")
    for name, figure, command in [
        ("large17-shards-2x1", "the same large17 generation by two shard processes at once, one thread each, and the merge (offspring written)", SHARDS_2X1),
        ("large17-shards-1x2", "the same large17 generation by one shard process on two threads, and the merge: the cost of sharding itself", SHARDS_1X2),
    ]:
        t = load_time(Path(results) / f"{name}.time")
        row(s, figure + ": wall time", t and t[0], "one process, two threads", one and one[0], command=command + " (under /usr/bin/time)")
        row(s, figure + ": peak memory (largest process)", None if t is None else f"{t[1]:.0f} MiB", command=command + " (under /usr/bin/time)", kind="count")

    groups_txt = Path(results) / "groups.txt"
    if groups_txt.is_file():
        import re
        for line in groups_txt.read_text().splitlines():
            m_pool = re.match(r"^(\w+): (\d+) shapes, a pool of (\d+) part groups \((\d+) per part\)", line)
            if m_pool and m_pool.group(1) in ("mixed4", "large17"):
                name, shapes, pool, per_part = m_pool.groups()
                row("Part-group pools", f"{name} ({shapes} shapes): part groups, null groups included (paper, mixed4: 17)",
                    f"{pool}", "the per-part enumeration (GroupParams::per_part)", None, command=GROUPS, kind="count",
                    note=f"{per_part} per part")
                rows[-1]["baseline_value_text"] = per_part

    scaling_rows = []
    speedup = None
    if scaling:
        scaling_rows = scaling.get("rows", scaling if isinstance(scaling, list) else [])
        speedup = scaling.get("speedup") if isinstance(scaling, dict) else None

    page = []
    m = machine()
    page.append("# Benchmarks\n")
    page.append("Written by `scripts/bench.sh` (do not edit by hand: rerun it). Every figure below was measured "
                "in that one run, on this machine; a ratio compares like with like in the same run. "
                "Criterion figures are medians. The same figures are in `docs/benchmarks.json`.\n")
    page.append(f"- commit: `{m['commit']}`\n- date: {m['date']}\n- CPU: {m['cpu']}, {m['threads']} hardware threads (LFD distance kernel: {m['lfd_kernel']})\n"
                f"- {m['rustc']}; default target features (no `-C target-cpu`; the distance picks its kernel at run time), as Chen's program is built (`-O2`, no `-march`)\n- OS: {m['os']}\n")
    section = None
    for r in rows:
        if r["section"] != section:
            section = r["section"]
            page.append(f"\n## {section}\n")
            page.append("| figure | ours | baseline | baseline value | ratio | command |")
            page.append("| --- | --- | --- | --- | --- | --- |")
        ours = r["ours"] if r["kind"] == "count" else fmt_time(r["ours"])
        if ours is None:
            ours = "not measured"
        base = r["baseline"] or "—"
        if r.get("baseline_value_text") is not None:
            base_v = r["baseline_value_text"]
        else:
            base_v = "—" if r["baseline"] is None else fmt_time(r["baseline_value"])
        ratio = "—" if r["ratio"] is None else f"{r['ratio']:.1f}×"
        page.append(f"| {r['figure']} | {ours} | {base} | {base_v} | {ratio} | `{r['command']}` |")
    population = scaling.get("population", "mixed4") if isinstance(scaling, dict) else "mixed4"
    page.append(f"\n## Scaling of one generation ({population})\n")
    if scaling_rows:
        page.append(f"Command: `{SCALING}`.\n")
        if speedup is not None:
            page.append(f"Speed-up from one thread to two: {speedup:.2f}×.\n")
        page.append("Each row runs in its own process; time per crossover shows whether a generation grows linearly with its crossovers.\n")
        page.append("| crossovers | threads | wall time | time per crossover | peak memory | valid offspring | offspring kept |")
        page.append("| --- | --- | --- | --- | --- | --- | --- |")
        for r in scaling_rows:
            n, t = r.get("crossovers"), r.get("seconds")
            per = fmt_time(t / n) if n and t else "—"
            peak = "—" if r.get("peak_mib") is None else f"{r['peak_mib']:.0f} MiB"
            page.append(f"| {n} | {r.get('threads')} | {fmt_time(t)} | {per} | {peak} | "
                        f"{r.get('valid', '—')} | {r.get('offspring_kept', '—')} |")
        for s in scaling.get("speedups", []) if isinstance(scaling, dict) else []:
            if s.get("speedup") is not None:
                page.append(f"\n- {s['crossovers']} crossovers: {s['speedup']:.2f}× from one thread to two")
        svg = scaling_svg(scaling_rows)
        if svg:
            svg_path = Path(md_path).with_name("benchmarks-scaling.svg")
            write_atomic(svg_path, svg)
            page.append(f"\n![time per generation against crossovers]({svg_path.name})\n")
    else:
        page.append("not measured (no target/bench/scaling.json).\n")
    write_atomic(Path(md_path), "\n".join(page) + "\n")
    write_atomic(Path(json_path), json.dumps({"machine": m, "rows": rows, "scaling": scaling}, indent=2, ensure_ascii=False) + "\n")


def scaling_svg(rows):
    """Wall time against crossovers, one line per thread count, log-log axes."""
    import math

    pts = [(r["crossovers"], r["seconds"], r["threads"]) for r in rows
           if r.get("crossovers") and r.get("seconds")]
    if len(pts) < 2:
        return None
    w, h, pad = 480, 300, 50
    xs = [math.log10(p[0]) for p in pts]
    ys = [math.log10(p[1]) for p in pts]
    x0, x1 = min(xs), max(xs)
    y0, y1 = min(ys), max(ys)
    if x1 == x0 or y1 == y0:
        return None
    sx = lambda v: pad + (math.log10(v) - x0) / (x1 - x0) * (w - 2 * pad)
    sy = lambda v: h - pad - (math.log10(v) - y0) / (y1 - y0) * (h - 2 * pad)
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" font-family="sans-serif" font-size="11">',
           f'<rect width="{w}" height="{h}" fill="white"/>',
           f'<line x1="{pad}" y1="{h - pad}" x2="{w - pad}" y2="{h - pad}" stroke="black"/>',
           f'<line x1="{pad}" y1="{pad}" x2="{pad}" y2="{h - pad}" stroke="black"/>',
           f'<text x="{w / 2}" y="{h - 12}" text-anchor="middle">crossovers (log)</text>',
           f'<text x="14" y="{h / 2}" transform="rotate(-90 14 {h / 2})" text-anchor="middle">seconds (log)</text>']
    colours = {1: "#c0392b", 2: "#2471a3"}
    for threads in sorted({p[2] for p in pts}):
        line = sorted((p for p in pts if p[2] == threads), key=lambda p: p[0])
        c = colours.get(threads, "#555")
        path = " ".join(f"{sx(p[0]):.1f},{sy(p[1]):.1f}" for p in line)
        out.append(f'<polyline points="{path}" fill="none" stroke="{c}" stroke-width="2"/>')
        for p in line:
            out.append(f'<circle cx="{sx(p[0]):.1f}" cy="{sy(p[1]):.1f}" r="3" fill="{c}"/>')
            out.append(f'<text x="{sx(p[0]) + 4:.1f}" y="{sy(p[1]) - 4:.1f}">{p[1]:.2f} s</text>')
        out.append(f'<text x="{w - pad - 70}" y="{pad + 14 * threads}" fill="{c}">{threads} thread{"s" if threads > 1 else ""}</text>')
    for p in sorted({p[0] for p in pts}):
        out.append(f'<text x="{sx(p):.1f}" y="{h - pad + 14}" text-anchor="middle">{p}</text>')
    out.append("</svg>")
    return "\n".join(out) + "\n"


def write_atomic(path, text):
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(text)
    os.replace(tmp, path)


if __name__ == "__main__":
    main()
