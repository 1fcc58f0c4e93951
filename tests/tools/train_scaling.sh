#!/usr/bin/env bash
# Samples per second of `demea train` on 1 process and on 2 processes on loopback (one thread each,
# the same global batch of 8), run side by side in one call: prints both figures and their ratio.
# usage: train_scaling.sh DEMEA DATA_DIR TEMPLATE [EPOCHS] [MODEL] [LATENT]
set -euo pipefail
demea="$1" data="$2" template="$3" epochs="${4:-2}" model="${5:-demea}" latent="${6:-8}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
common=(train --data "$data" --template "$template" --model "$model" --latent "$latent" --epochs "$epochs" --threads 1)
rate() { tr '\r' '\n' <"$1" | sed -n 's/.* \([0-9.e+]*\) samples\/s over.*/\1/p' | tail -1; }

"$demea" "${common[@]}" --batch-size 8 --out "$work/one.demea" >"$work/one.log" 2>&1
port=$(( 29600 + RANDOM % 1000 ))
"$demea" "${common[@]}" --batch-size 4 --out "$work/two.demea" --world-size 2 --rank 1 --master 127.0.0.1:$port \
  >"$work/r1.log" 2>&1 &
"$demea" "${common[@]}" --batch-size 4 --out "$work/two.demea" --world-size 2 --rank 0 --master 127.0.0.1:$port \
  >"$work/two.log" 2>&1
wait
one=$(rate "$work/one.log") two=$(rate "$work/two.log")
params=$(sed -n 's/.* \([0-9]*\) parameters$/\1/p' "$work/one.log")
echo "1 process:   $one samples/s"
echo "2 processes: $two samples/s"
echo "ratio:       $(python3 -c "print(round($two / $one, 3))")"
# Gloo's ring allreduce sends 2 (N - 1) / N times the gradient per rank and step: N = 2, 4 bytes a float.
echo "parameters:  $params ($(python3 -c "print(round($params * 4 / 2**20, 2))") MiB of gradients sent per rank and step at 2 ranks)"
