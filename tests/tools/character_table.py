#!/usr/bin/env python3
"""The characters table (docs/characters.md): `demea character` with its defaults on every skinned
asset of Debian's assimp-testmodels and on the shipped hand, and the CA baseline on the same
dataset and split.

Usage: character_table.py --demea BUILD/engine/cli/demea --work DIR [--minutes M] [--threads T]
                          [--only NAME...] [--out docs/characters.md]

Each asset is probed with `demea data pose` (an asset without a skin is not a character). An asset
with fewer than MIN_LIMB_CHAINS limb chains or MIN_VERTICES vertices is not a character (a bone
test, a camera rig, the stand-in mesh Assimp gives a BVH or CSM motion file) and is listed but not
trained. Results are kept per asset in the work
folder (one JSON each), so a rerun only trains what is missing; --only retrains the named assets.
Goal for a real skeleton (the characters issue): held-out mean error at most 1.5% of the rest
pose's bounding-box diagonal and edge-change p99 at most 0.35.
"""
import argparse
import json
import os
import pathlib
import subprocess
import sys
import time

MODEL_EXTENSIONS = {".iqm", ".fbx", ".glb", ".gltf", ".dae", ".x", ".md5mesh", ".smd", ".b3d", ".ms3d", ".ogex",
                    ".bvh", ".csm", ".blend", ".xml", ".cob", ".mdl", ".md2", ".md3", ".3d", ".irr", ".ase", ".lwo",
                    ".lws", ".x3d", ".xgl", ".zgl", ".3ds", ".ac", ".obj", ".ply"}
MIN_LIMB_CHAINS = 3
MIN_VERTICES = 300
GOAL_MEAN_PERCENT = 1.5
GOAL_EDGE_P99 = 0.35
REPO = pathlib.Path(__file__).resolve().parents[2]


def candidates():
    listed = subprocess.run(["dpkg", "-L", "assimp-testmodels"], capture_output=True, text=True).stdout.split()
    files = sorted(p for p in listed if pathlib.Path(p).suffix.lower() in MODEL_EXTENSIONS and os.path.isfile(p))
    return [str(REPO / "resources/hand/generic-hand-left.glb")] + files


def run(cmd, log=None):
    result = subprocess.run(cmd, capture_output=True, text=True)
    if log:
        pathlib.Path(log).write_text(result.stdout + result.stderr)
    return result


def probe(demea, asset, work):
    """The asset's pose dataset summary, or None where it has no skin."""
    out = work / "probe"
    subprocess.run(["rm", "-rf", str(out)])
    # The correlated space counts the rig's limb chains (the clips space reports none).
    probed = run([demea, "data", "pose", asset, "--count", "20", "--pose-space", "correlated", "--out", str(out)])
    if probed.returncode != 0:
        return {"error": (probed.stderr.strip().splitlines() or ["?"])[-1]}
    meta = json.loads((out / "meta.json").read_text())
    header = open(out / "template.ply", "rb").read(400).decode("latin-1")
    vertices = int(header.split("element vertex ")[1].split()[0])
    p = meta["provenance"]
    return {"vertices": vertices, "limb_chains": p.get("pose_space_summary", {}).get("limb_chains", 0),
            "clip_frames": p.get("clip_frames", 0)}


def name_of(asset):
    """A file name for the asset's results: its folder and stem (stems repeat across formats)."""
    path = pathlib.Path(asset)
    return f"{path.parent.name}-{path.stem}".replace(" ", "_")


def train_pair(demea, asset, work, minutes, threads):
    name = name_of(asset)
    bundle = work / f"{name}.demea"
    start = time.time()
    result = run([demea, "character", asset, "--out", str(bundle), "--minutes", str(minutes), "--threads", str(threads),
                  "--json"], work / f"{name}.log")
    if result.returncode != 0:
        return {"error": (result.stderr.strip().splitlines() or ["?"])[-1]}
    report = json.loads(result.stdout)
    report["seconds"] = time.time() - start
    latent = report["latent"]["size"]
    data = work / f"{name}.demea.work" / "data"
    template = work / f"{name}.demea.work" / "template.demea-template"
    ca = work / f"{name}-ca.demea"
    # CA trains as the character model did: its learning rate and schedule, read from its bundle.
    hyper = json.loads(run([demea, "bundle", "inspect", str(bundle), "--json"]).stdout)["hyper_parameters"]
    trained = run([demea, "train", "--data", str(data), "--template", str(template), "--model", "ca", "--latent",
                   str(latent), "--minutes", str(minutes), "--patience", "10", "--epochs", "100000", "--threads",
                   str(threads), "--learning-rate", str(hyper["learning_rate"]),
                   "--lr-schedule", hyper.get("learning_rate_schedule", "constant"), "--out", str(ca)], work / f"{name}-ca.log")
    if trained.returncode == 0:
        evaluated = run([demea, "eval", str(ca), "--data", str(data), "--json", "--threads", str(threads)])
        report["ca"] = json.loads(evaluated.stdout) if evaluated.returncode == 0 else {"error": evaluated.stderr.strip()}
    else:
        report["ca"] = {"error": (trained.stderr.strip().splitlines() or ["?"])[-1]}
    return report


def row(asset, probe_info, report):
    name = os.path.relpath(asset, "/usr/share/assimp/models") if asset.startswith("/usr/share") else "shipped hand"
    if "error" in probe_info:  # not skinned: listed only for the shipped hand, which is
        if name != "shipped hand":
            return None
        message = probe_info["error"].replace(str(REPO) + "/", "").replace("|", "/")
        return f"| {name} | | not posable: {message} | | | | | | | | |"
    real = probe_info["limb_chains"] >= MIN_LIMB_CHAINS and probe_info["vertices"] >= MIN_VERTICES
    if not real:
        return (f"| {name} | {probe_info['vertices']} | not a character ({probe_info['limb_chains']} limb chains; "
                f"one needs {MIN_LIMB_CHAINS} and a skin of {MIN_VERTICES} vertices) | | | | | | | | |")
    if report is None or "error" in report:
        return f"| {name} | {probe_info['vertices']} | failed: {report.get('error', 'not run') if report else 'not run'} | | | | | | | | |"
    diag = report["rest_diagonal"]
    e = report["test_errors"]
    art = e["artifacts"]
    floor = report.get("fit_floor") or {}
    ca = report.get("ca", {})
    mean_pct = 100 * e["mean"] / diag
    ok = mean_pct <= GOAL_MEAN_PERCENT and art["edge_change_p99"] <= GOAL_EDGE_P99
    ca_text = (f"{100 * ca['mean'] / diag:.2f}% / {ca['artifacts']['edge_change_p99']:.3f}" if "mean" in ca
               else ca.get("error", "-"))
    return (f"| {name} | {probe_info['vertices']} | {report['poses']['pose_space']} | {report['latent']['size']} "
            f"| {report['seconds'] / 60:.1f} | **{mean_pct:.2f}%** | **{art['edge_change_p99']:.3f}** "
            f"| {art['normal_deviation_p95_deg']:.1f} | {100 * floor.get('mean_error', 0) / diag:.3f}% / "
            f"{floor.get('edge_change_p99', 0):.3f} | {ca_text} | {'yes' if ok else 'no'} |")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--demea", required=True)
    parser.add_argument("--work", required=True)
    parser.add_argument("--minutes", type=float, default=15)
    parser.add_argument("--threads", type=int, default=0)
    parser.add_argument("--only", nargs="*", default=[])
    parser.add_argument("--out", default=str(REPO / "docs/characters.md"))
    args = parser.parse_args()
    work = pathlib.Path(args.work)
    work.mkdir(parents=True, exist_ok=True)
    rows = []
    for asset in candidates():
        info_file = work / f"{name_of(asset)}.probe.json"
        if info_file.exists():
            info = json.loads(info_file.read_text())
        else:
            info = probe(args.demea, asset, work)
            info_file.write_text(json.dumps(info))
        report = None
        real = "error" not in info and info["limb_chains"] >= MIN_LIMB_CHAINS and info["vertices"] >= MIN_VERTICES
        result_file = work / f"{name_of(asset)}.result.json"
        if real:
            if result_file.exists() and name_of(asset) not in args.only:
                report = json.loads(result_file.read_text())
            else:
                print(f"training {asset} ({args.minutes} min, then CA)", file=sys.stderr, flush=True)
                report = train_pair(args.demea, asset, work, args.minutes, args.threads)
                result_file.write_text(json.dumps(report))
        rows.append(row(asset, info, report))
    intro = (
        "Made by `python3 tests/tools/character_table.py --demea BUILD/engine/cli/demea --work DIR "
        f"--minutes {args.minutes:g} --threads {args.threads}` on {time.strftime('%Y-%m-%d')}: every asset of Debian's "
        "`assimp-testmodels` that `demea data pose` reads as skinned, and the shipped hand. Each row is the default "
        f"command (its pose space, latent and stretch limit) with a budget of {args.minutes:g} minutes, then CA "
        "trained with the same budget and latent on the same dataset and split. Errors are on the held-out poses, as "
        "a share of the rest pose's bounding-box diagonal. Goal: mean at most 1.5% and edge-change p99 at most 0.35.")
    table = "\n".join([
        intro, "",
        "| asset | vertices | pose space | latent | minutes | DEMEA mean | edge p99 | normal p95 (deg) "
        "| fit floor mean / edge p99 | CA mean / edge p99 | goal |",
        "|---|---|---|---|---|---|---|---|---|---|---|"] + [r for r in rows if r])
    # Only the part between the markers is the script's: the rest of the page is prose.
    out = pathlib.Path(args.out)
    begin, end = "<!-- character_table.py: begin -->", "<!-- character_table.py: end -->"
    page = out.read_text() if out.exists() else f"# Characters\n\n{begin}\n{end}\n"
    if begin not in page or end not in page:
        page += f"\n{begin}\n{end}\n"
    head, rest = page.split(begin, 1)
    text = head + begin + "\n" + table + "\n" + end + rest.split(end, 1)[1]
    tmp = out.with_name(out.name + ".tmp")
    tmp.write_text(text)
    tmp.replace(out)
    print(table)


if __name__ == "__main__":
    main()
