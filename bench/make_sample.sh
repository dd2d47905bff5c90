#!/usr/bin/env bash
# Records data/sample, the small dataset shipped with the code and the default of `vrdemo query`
# (docs/dataset.md): 12 pancake and 8 pizza episodes at 15 frames per simulated second, which
# keeps it under 25 MB. The seeds were chosen so that both measured outcomes (success and
# failure) occur in each task (re-recorded 2026-12-12 with the pour assist and the logged
# hand targets: pancake 6 / 6, pizza 4 / 4). Re-running it completes a partial sample and
# rewrites nothing; after a change to the simulation, remove data/sample first to record it
# anew.
set -euo pipefail
cd "$(dirname "$0")/.."
vrdemo=".venv/bin/vrdemo"
"$vrdemo" record pancake -n 12 --seed 1 --out data/sample --rate 15 --jobs 2
"$vrdemo" record pizza -n 8 --seed 1 --out data/sample --rate 15 --jobs 2
du -sh data/sample
