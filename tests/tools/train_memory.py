#!/usr/bin/env python3
"""Resident memory of `demea train` per epoch (issue 17's soak of training).

Generates a small hand dataset, trains on it for EPOCHS epochs with one thread, reads the trainer's
resident set size (/proc/PID/statm) every 20 ms and takes, for each epoch, the reading when its row
lands in OUT.loss.csv. Prints every epoch's figure and the least-squares slope after the warm-up
epochs, in KiB per epoch, and fails when it exceeds --limit.

usage: train_memory.py DEMEA [--epochs E] [--count N] [--max-samples M] [--warmup W] [--limit KIB]
"""
import argparse
import os
import subprocess
import sys
import tempfile
import time


def resident_kib(pid):
    try:
        with open(f"/proc/{pid}/statm") as statm:
            return int(statm.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 1024
    except (OSError, IndexError, ValueError):
        return None


def rows(csv_path):
    try:
        with open(csv_path) as csv:
            return max(0, sum(1 for line in csv if line.strip()) - 1)  # less the header
    except OSError:
        return 0


def slope(xs, ys):
    n = len(xs)
    if n < 2:
        return 0.0
    mx, my = sum(xs) / n, sum(ys) / n
    sxx = sum((x - mx) ** 2 for x in xs)
    return sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sxx if sxx else 0.0


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("demea")
    parser.add_argument("--epochs", type=int, default=12)
    parser.add_argument("--count", type=int, default=300, help="hand samples to generate")
    parser.add_argument("--max-samples", type=int, default=0, help="train on the first M samples (0: all)")
    parser.add_argument("--warmup", type=int, default=2, help="epochs left out of the slope")
    parser.add_argument("--limit", type=float, default=256, help="steepest slope that passes, KiB per epoch")
    args = parser.parse_args()
    if args.epochs < args.warmup + 2:
        sys.exit(f"--epochs must be at least --warmup + 2 ({args.warmup + 2})")
    with tempfile.TemporaryDirectory(prefix="demea_train_memory_") as work:
        data, out = os.path.join(work, "hand"), os.path.join(work, "hand.demea")
        generated = subprocess.run([args.demea, "data", "hand", "--count", str(args.count), "--seed", "1", "--out", data],
                                   capture_output=True, text=True)
        if generated.returncode != 0:
            sys.exit(f"demea data hand exited with {generated.returncode}: {generated.stderr.strip()}")
        command = [args.demea, "train", "--data", data, "--template", os.path.join(data, "template.ply"),
                   "--model", "demea", "--latent", "8", "--epochs", str(args.epochs), "--threads", "1", "--seed", "1",
                   "--max-samples", str(args.max_samples), "--out", out]
        log = open(os.path.join(work, "train.log"), "w")
        trainer = subprocess.Popen(command, stdout=log, stderr=subprocess.STDOUT)
        per_epoch, last = [], None
        while trainer.poll() is None:
            kib = resident_kib(trainer.pid)
            last = kib if kib is not None else last
            while last is not None and rows(out.replace(".demea", ".loss.csv")) > len(per_epoch):
                per_epoch.append(last)
            time.sleep(0.02)
        log.close()
        if trainer.returncode != 0:
            sys.stdout.write(open(os.path.join(work, "train.log")).read())
            sys.exit(f"demea train exited with {trainer.returncode}")
    if len(per_epoch) < args.epochs:
        sys.exit(f"only {len(per_epoch)} of {args.epochs} epochs were sampled")
    for epoch, kib in enumerate(per_epoch, 1):
        print(f"epoch {epoch}: resident {kib / 1024:.1f} MiB")
    xs = list(range(args.warmup + 1, len(per_epoch) + 1))
    per = slope(xs, per_epoch[args.warmup:])
    verdict = "ok" if per <= args.limit else "TOO STEEP"
    print(f"demea train, {args.epochs} epochs on {args.max_samples or args.count} of {args.count} hand samples: "
          f"resident {per_epoch[args.warmup] / 1024:.1f} MiB after {args.warmup} warm-up epochs, "
          f"{per_epoch[-1] / 1024:.1f} MiB after the last; slope {per:.1f} KiB per epoch "
          f"(limit {args.limit:g}) {verdict}")
    return 0 if per <= args.limit else 1


if __name__ == "__main__":
    sys.exit(main())
