#!/usr/bin/env python3
"""`demea template` over every mesh of Debian's assimp-testmodels.

Every file that Assimp loads and that holds at least 300 vertices in triangles must get a
template, or fail with one line that names the file, and every template's ED graph must cover its
mesh (coverage within 2.5 node spacings along the surface). Prints the table (file, vertices, parts,
levels, graph nodes, seconds, result); --table FILE writes it as Markdown; exits 1 when fewer
than --min-success of the eligible files succeed or a failure's reason is not a one-line error
naming the file. With --characters, every eligible file with a skin also goes through
`demea character FILE --poses 200 --epochs 1` and gets a second table (test error in the asset's
units).
"""
import argparse
import concurrent.futures
import json
import os
import subprocess
import sys
import tempfile
import time

NOT_MESHES = {"png", "jpg", "jpeg", "tga", "bmp", "dds", "gif", "tif", "tiff", "pcx", "psd", "ktx", "txt", "md",
              "bin", "mtl", "glsl", "vert", "frag", "pdf", "html", "htm", "cfg", "shader", "material", "program",
              "wav", "skin", "mat", "license", "readme", "py", "sh", "gz", "zip"}
MIN_SURFACE_VERTICES = 300
# Coverage (farthest vertex from a node, in median node spacings, along the surface) must stay
# within 2.5 on every template.
COVERAGE_LIMIT = 2.5
COVERAGE_NOTE = (
    "Coverage is the farthest vertex from its nearest ED node in median node spacings, both along the mesh's "
    "edges (docs/templates.md; the graph is even below 2.5); skinning leaks is the share of vertices with over "
    "5% of their weight on nodes whose path along the surface is over 2.5 times the straight line.")


def corpus_files():
    listed = subprocess.run(["dpkg", "-L", "assimp-testmodels"], check=True, capture_output=True, text=True).stdout
    files = []
    for path in listed.splitlines():
        if not os.path.isfile(path):
            continue
        extension = path.rsplit(".", 1)[-1].lower() if "." in os.path.basename(path) else ""
        if extension and extension not in NOT_MESHES:
            files.append(path)
    return sorted(files)


def classify(report):
    if "load_error" in report:
        report["result"], report["error"] = "not loaded", report.pop("load_error")
    elif report.get("graph_nodes"):
        report["result"] = "ok"
    else:
        report["result"] = "failed"  # loaded, but no template: the reason is report["error"]
    return report


def run_one(demea, path, timeout):
    start = time.monotonic()
    try:
        done = subprocess.run([demea, "template", path, "--json"], capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return {"mesh": path, "result": "timeout", "seconds": timeout, "error": f"no answer within {timeout} s"}
    except OSError as e:
        sys.exit(f"template_corpus: cannot run {demea}: {e}")
    lines = [line for line in done.stdout.splitlines() if line.startswith("{")]
    if lines:
        return classify(json.loads(lines[-1]))
    if done.returncode < 0:
        return {"mesh": path, "result": "failed", "seconds": time.monotonic() - start,
                "error": f"{path}: demea was killed by signal {-done.returncode}"}
    return {"mesh": path, "result": "not loaded", "seconds": time.monotonic() - start, "error": done.stderr.strip()}


def run_batch(demea, paths, timeout):
    """One process for many files (demea's start-up, LibTorch's, is most of a small file's time);
    files a crash or the timeout left without a line run again one at a time."""
    try:
        done = subprocess.run([demea, "template", *paths, "--json"], capture_output=True, text=True,
                              timeout=timeout * len(paths))
        stdout = done.stdout
    except subprocess.TimeoutExpired as e:
        stdout = e.stdout.decode() if isinstance(e.stdout, bytes) else (e.stdout or "")
    except OSError as e:
        sys.exit(f"template_corpus: cannot run {demea}: {e}")
    reports = {}
    for line in stdout.splitlines():
        if line.startswith("{"):
            report = json.loads(line)
            reports[report["mesh"]] = classify(report)
    return [reports[p] if p in reports else run_one(demea, p, timeout) for p in paths]


# Reasons an asset has nothing to pose: not a failure of the pipeline.
NOT_RIGGED = ("no skin", "nothing to pose", "no skinned-asset source")


def run_character(demea, path, timeout, work):
    out = os.path.join(work, os.path.basename(path).replace(".", "_") + ".demea")
    start = time.monotonic()
    try:
        done = subprocess.run([demea, "character", path, "--out", out, "--poses", "200", "--epochs", "1", "--json"],
                              capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return {"mesh": path, "result": "timeout", "seconds": timeout, "error": f"no answer within {timeout} s"}
    report = {"mesh": path, "seconds": time.monotonic() - start}
    lines = [line for line in done.stdout.splitlines() if line.startswith("{")]
    if done.returncode == 0 and lines:
        report.update(json.loads(lines[-1]))
        report["result"] = "ok"
    else:
        error = done.stderr.strip().splitlines()[-1] if done.stderr.strip() else f"exit {done.returncode}"
        report["result"] = "not rigged" if any(r in error for r in NOT_RIGGED) else "failed"
        report["error"] = error
    return report


def character_table(rows):
    out = ["| file | vertices | parts | graph nodes | test error (mean) | seconds | result |",
           "| --- | ---: | ---: | ---: | ---: | ---: | --- |"]
    for r in rows:
        t = r.get("template", {})
        e = r.get("test_errors", {})
        error = f'{e.get("mean", 0):.4g} {e.get("units", "")}' if e else ""
        result = r["result"] if r["result"] == "ok" else f'{r["result"]}: {r.get("error", "")}'.replace("|", "/")
        out.append(f'| {short(r["mesh"])} | {t.get("vertices", "")} | {t.get("parts", "")} | {t.get("graph_nodes", "")} | '
                   f'{error} | {r["seconds"]:.1f} | {result} |')
    return "\n".join(out)


def short(path):
    marker = "/models/"
    return path[path.index(marker) + len(marker):] if marker in path else path


def table(rows):
    out = ["| file | vertices | parts | levels | graph nodes | coverage | skinning leaks | seconds | result |",
           "| --- | ---: | ---: | --- | ---: | ---: | ---: | ---: | --- |"]
    for r in rows:
        result = r["result"] if r["result"] == "ok" else f'{r["result"]}: {r.get("error", "")}'.replace("|", "/")
        levels = " ".join(str(n) for n in r.get("levels", []))
        coverage = f'{r["coverage"]["farthest"]:.2f}' if "coverage" in r else ""
        leaks = f'{100.0 * r["skinning_leaks"]:.1f}%' if "skinning_leaks" in r else ""
        out.append(f'| {short(r["mesh"])} | {r.get("vertices", "")} | {r.get("parts", "")} | {levels} | '
                   f'{r.get("graph_nodes", "")} | {coverage} | {leaks} | {r["seconds"]:.2f} | {result} |')
    return "\n".join(out)


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("demea", help="path of the demea executable")
    parser.add_argument("--table", help="write the Markdown table of eligible files here")
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--timeout", type=int, default=300, help="seconds per file")
    parser.add_argument("--min-success", type=float, default=0.95)
    parser.add_argument("--characters", action="store_true", help="also train every skinned file for one epoch")
    args = parser.parse_args()

    files = corpus_files()
    if not files:
        sys.exit("template_corpus: assimp-testmodels lists no mesh files (is the package installed?)")
    batches = [files[i::args.jobs * 8] for i in range(args.jobs * 8)]
    with concurrent.futures.ThreadPoolExecutor(args.jobs) as pool:
        reports = [r for batch in pool.map(lambda b: run_batch(args.demea, b, args.timeout), batches) for r in batch]
    reports.sort(key=lambda r: r["mesh"])
    eligible = [r for r in reports if r["result"] != "not loaded" and
                (r["result"] == "timeout" or r.get("surface_vertices", 0) >= MIN_SURFACE_VERTICES)]
    succeeded = [r for r in eligible if r["result"] == "ok"]
    bad_reasons = [r for r in eligible if r["result"] == "failed" and
                   ("\n" in r.get("error", "") or r["mesh"] not in r.get("error", ""))]
    poor_coverage = [r for r in succeeded if r.get("coverage", {}).get("farthest", 0) > COVERAGE_LIMIT]
    text = table(eligible)
    print(text)
    summary = (f"{len(files)} files, {len(reports) - sum(r['result'] == 'not loaded' for r in reports)} loaded, "
               f"{len(eligible)} with >= {MIN_SURFACE_VERTICES} vertices in triangles: {len(succeeded)} templates "
               f"({100.0 * len(succeeded) / max(1, len(eligible)):.1f}%), "
               f"{sum(r['seconds'] for r in eligible):.1f} s in all")
    if succeeded:
        worst = max(succeeded, key=lambda r: r.get("coverage", {}).get("farthest", 0))
        summary += f"; worst coverage {worst['coverage']['farthest']:.2f} ({short(worst['mesh'])})"
    print(summary)
    characters_text = ""
    failed_characters = []
    if args.characters:
        with tempfile.TemporaryDirectory() as work, concurrent.futures.ThreadPoolExecutor(args.jobs) as pool:
            characters = list(pool.map(lambda r: run_character(args.demea, r["mesh"], args.timeout, work), eligible))
        rigged = [r for r in characters if r["result"] != "not rigged"]
        failed_characters = [r for r in rigged if r["result"] != "ok"]
        characters_text = character_table(rigged)
        print(characters_text)
        print(f"{len(rigged)} skinned files: {len(rigged) - len(failed_characters)} models")
        characters_text = ("\n\n## `demea character FILE --poses 200 --epochs 1` on every skinned file\n\n"
                           "Test error after one epoch (a check that the whole path runs, not a trained model), "
                           f"in the asset's units as `--units` left them (m).\n\n{characters_text}\n")
    if args.table:
        tmp = args.table + ".tmp"
        with open(tmp, "w") as f:
            f.write("# `demea template` over Debian's assimp-testmodels\n\n"
                    f"Written by `tests/tools/template_corpus.py {os.path.relpath(args.demea)} --jobs {args.jobs} "
                    f"--table {args.table}{' --characters' if args.characters else ''}`.\n"
                    "Every file Assimp loads with at least 300 vertices in triangles; seconds are each file's load "
                    "and template time inside `demea template FILE... --json`, "
                    f"{args.jobs} process{'es' if args.jobs > 1 else ''} at a time on {os.cpu_count()} cores.\n\n"
                    f"{COVERAGE_NOTE}\n\n"
                    f"{summary}\n\n{text}\n{characters_text}")
        os.replace(tmp, args.table)
    for r in bad_reasons:
        print(f"template_corpus: {short(r['mesh'])}: the reason is not one line naming the file: {r.get('error')!r}")
    for r in poor_coverage:
        print(f"template_corpus: {short(r['mesh'])}: the ED graph leaves a vertex {r['coverage']['farthest']:.2f} "
              f"node spacings from every node (limit {COVERAGE_LIMIT})")
    for r in failed_characters:
        print(f"template_corpus: demea character failed on {short(r['mesh'])}: {r.get('error')}")
    if len(succeeded) < args.min_success * len(eligible) or bad_reasons or failed_characters or poor_coverage:
        sys.exit(1)


if __name__ == "__main__":
    main()
