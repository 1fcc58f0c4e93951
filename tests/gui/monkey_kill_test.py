#!/usr/bin/env python3
"""Crash recovery under a monkey (issue 31): `demea-studio --monkey` is killed with SIGKILL at a
random moment, `--kills` times (the monkey pausing `--pause-ms` between actions, as a user does); after each kill a fresh Studio (`--monkey-restore`, the same
sandbox) must offer the autosave and restore a state that the killed Studio held at some moment
of the last 10 seconds before the kill: the model, the latent, the handles, pins, keyframes and
the undo history, compared as the digest the killed run logged at every change
(`--monkey-state-log`). Run under xvfb-run; prints one line per kill."""
import argparse
import os
import random
import shutil
import signal
import subprocess
import sys
import time

WINDOW_MS = 10000


def states_of(path):
    states = []
    if os.path.exists(path):
        with open(path) as f:
            for line in f:
                parts = line.split()
                if len(parts) == 3 and parts[0] == "STATE":
                    states.append((int(parts[1]), parts[2]))
    return states


def allowed_states(states, kill_ms):
    """The states in effect during the last WINDOW_MS before the kill."""
    before = [d for t, d in states if t <= kill_ms - WINDOW_MS]
    allowed = {before[-1] if before else "none"}
    allowed.update(d for t, d in states if kill_ms - WINDOW_MS < t <= kill_ms)
    return allowed


def tail(path, lines=30):
    try:
        with open(path, errors="replace") as f:
            return "".join(f.readlines()[-lines:])
    except OSError:
        return ""


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--studio", required=True)
    parser.add_argument("--dir", required=True)
    parser.add_argument("--kills", type=int, default=10)
    parser.add_argument("--seed", type=int, default=100)
    parser.add_argument("--min-seconds", type=float, default=2)
    parser.add_argument("--max-seconds", type=float, default=20)
    # A user pauses between actions: edits then live long enough to be autosaved.
    parser.add_argument("--pause-ms", type=int, default=700)
    args = parser.parse_args()
    shutil.rmtree(args.dir, ignore_errors=True)
    os.makedirs(args.dir)
    sandbox = os.path.join(args.dir, "sandbox")
    rng = random.Random(args.seed)
    failures, restored_count = [], 0
    for kill in range(args.kills):
        seed = args.seed + kill
        log = os.path.join(args.dir, f"state-{kill}.log")
        out_path = os.path.join(args.dir, f"monkey-{kill}.out")
        with open(out_path, "w") as out:
            child = subprocess.Popen([args.studio, "--monkey", "1000000", "--seed", str(seed), "--monkey-dir", sandbox,
                                      "--monkey-state-log", log, "--monkey-pause-ms", str(args.pause_ms)],
                                     stdout=out, stderr=subprocess.STDOUT)
        give_up = time.monotonic() + 180
        while not states_of(log) and child.poll() is None and time.monotonic() < give_up:
            time.sleep(0.1)
        if child.poll() is not None or not states_of(log):
            child.kill()
            child.wait()
            failures.append(f"kill {kill}: the monkey (seed {seed}) ended or never started:\n{tail(out_path)}")
            continue
        delay = rng.uniform(args.min_seconds, args.max_seconds)
        time.sleep(delay)
        if child.poll() is not None:
            failures.append(f"kill {kill}: the monkey (seed {seed}) ended by itself (exit {child.returncode}):\n{tail(out_path)}")
            continue
        kill_ms = int(time.monotonic() * 1000)
        os.kill(child.pid, signal.SIGKILL)
        child.wait()
        states = states_of(log)
        allowed = allowed_states(states, kill_ms)
        restore = subprocess.run([args.studio, "--monkey-restore", "--monkey-dir", sandbox], capture_output=True, text=True,
                                 timeout=300)
        lines = restore.stdout.splitlines()
        restored = next((l.split()[1] for l in lines if l.startswith("RESTORED ")), None)
        pending = next((l.split()[1] for l in lines if l.startswith("PENDING ")), "?")
        last_action = next((l for l in reversed(tail(out_path, 200).splitlines()) if l.startswith("monkey seed")), "")
        at = [t for t, d in states if d == restored]
        age = f", {(kill_ms - max(at)) / 1000:.1f} s before the kill" if at and restored != "none" else ""
        ok = restored in allowed
        # The last state held long enough for its autosave (3 s after a change, plus the write):
        # the restore must bring back exactly that one.
        last_t, last = states[-1] if states else (0, "none")
        held = (kill_ms - last_t) / 1000
        if held > 5 and restored != last:
            ok = False
        restored_count += restored not in (None, "none")
        print(f"kill {kill}: seed {seed}, after {delay:.1f} s, {len(states)} states logged, offered {pending}, restored "
              f"{restored}{age}, the last state held {held:.1f} s: {'ok' if ok else 'WRONG'} (in effect in the last 10 s: {sorted(allowed)}); last action: "
              f"{last_action[:160]}", flush=True)
        if not ok:
            failures.append(f"kill {kill}: restored {restored}, expected one of {sorted(allowed)}\n{restore.stdout}\n{restore.stderr[-3000:]}")
    print(f"{args.kills} kills, {restored_count} restored an edit, {len(failures)} failed")
    for failure in failures:
        print("FAILED", failure)
    if restored_count == 0:
        print("FAILED: no kill left an edit to restore")
        return 1
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
