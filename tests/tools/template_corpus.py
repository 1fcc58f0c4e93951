#!/usr/bin/env python3
"""`demea template` over every mesh of Debian's assimp-testmodels.

Every file that Assimp loads and that holds at least 300 vertices in triangles must get a
template, or fail with one line that names the file. Prints the table (file, vertices, parts,
levels, graph nodes, seconds, result); --table FILE writes it as Markdown; exits 1 when fewer
than --min-success of the eligible files succeed or a failure's reason is not a one-line error
naming the file.
"""
import argparse
import concurrent.futures
import json
import os
import subprocess
import sys
import time

NOT_MESHES = {"png", "jpg", "jpeg", "tga", "bmp", "dds", "gif", "tif", "tiff", "pcx", "psd", "ktx", "txt", "md",
              "bin", "mtl", "glsl", "vert", "frag", "pdf", "html", "htm", "cfg", "shader", "material", "program",
              "wav", "skin", "mat", "license", "readme", "py", "sh", "gz", "zip"}
MIN_SURFACE_VERTICES = 300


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


def run_one(demea, path, timeout):
    start = time.monotonic()
    try:
        done = subprocess.run([demea, "template", path, "--json"], capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return {"mesh": path, "result": "timeout", "seconds": timeout, "error": f"no answer within {timeout} s"}
    seconds = time.monotonic() - start
    lines = [line for line in done.stdout.splitlines() if line.startswith("{")]
    report = json.loads(lines[-1]) if lines else {}
    report["mesh"] = path
    report["seconds"] = seconds
    if done.returncode == 0 and report.get("graph_nodes"):
        report["result"] = "ok"
    elif "vertices" in report:  # loaded, but no template: the reason is report["error"]
        report["result"] = "failed"
    else:
        report["result"] = "not loaded"
        report["error"] = done.stderr.strip()
    return report


def short(path):
    marker = "/models/"
    return path[path.index(marker) + len(marker):] if marker in path else path


def table(rows):
    out = ["| file | vertices | parts | levels | graph nodes | seconds | result |",
           "| --- | ---: | ---: | --- | ---: | ---: | --- |"]
    for r in rows:
        result = r["result"] if r["result"] == "ok" else f'{r["result"]}: {r.get("error", "")}'.replace("|", "/")
        levels = " ".join(str(n) for n in r.get("levels", []))
        out.append(f'| {short(r["mesh"])} | {r.get("vertices", "")} | {r.get("parts", "")} | {levels} | '
                   f'{r.get("graph_nodes", "")} | {r["seconds"]:.2f} | {result} |')
    return "\n".join(out)


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("demea", help="path of the demea executable")
    parser.add_argument("--table", help="write the Markdown table of eligible files here")
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--timeout", type=int, default=300, help="seconds per file")
    parser.add_argument("--min-success", type=float, default=0.95)
    args = parser.parse_args()

    files = corpus_files()
    if not files:
        sys.exit("template_corpus: assimp-testmodels lists no mesh files (is the package installed?)")
    with concurrent.futures.ThreadPoolExecutor(args.jobs) as pool:
        reports = list(pool.map(lambda f: run_one(args.demea, f, args.timeout), files))
    eligible = [r for r in reports if r["result"] != "not loaded" and
                (r["result"] == "timeout" or r.get("surface_vertices", 0) >= MIN_SURFACE_VERTICES)]
    succeeded = [r for r in eligible if r["result"] == "ok"]
    bad_reasons = [r for r in eligible if r["result"] == "failed" and
                   ("\n" in r.get("error", "") or r["mesh"] not in r.get("error", ""))]
    text = table(eligible)
    print(text)
    summary = (f"{len(files)} files, {len(reports) - sum(r['result'] == 'not loaded' for r in reports)} loaded, "
               f"{len(eligible)} with >= {MIN_SURFACE_VERTICES} vertices in triangles: {len(succeeded)} templates "
               f"({100.0 * len(succeeded) / max(1, len(eligible)):.1f}%), "
               f"{sum(r['seconds'] for r in eligible):.1f} s in all")
    print(summary)
    if args.table:
        tmp = args.table + ".tmp"
        with open(tmp, "w") as f:
            f.write("# `demea template` over Debian's assimp-testmodels\n\n"
                    f"Written by `tests/tools/template_corpus.py build/release/engine/cli/demea --table {args.table}`.\n"
                    "Every file Assimp loads with at least 300 vertices in triangles; seconds are wall time of "
                    "the whole command (load included) with two files at a time on 2 cores.\n\n"
                    f"{summary}\n\n{text}\n")
        os.replace(tmp, args.table)
    for r in bad_reasons:
        print(f"template_corpus: {short(r['mesh'])}: the reason is not one line naming the file: {r.get('error')!r}")
    if len(succeeded) < args.min_success * len(eligible) or bad_reasons:
        sys.exit(1)


if __name__ == "__main__":
    main()
