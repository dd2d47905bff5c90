#!/usr/bin/env bash
# Records data/sample, the small dataset shipped with the code and the default of `vrdemo query`
# (docs/dataset.md): 12 pancake and 8 pizza episodes at the recorder's default rates (frames
# 30 Hz, particles 10 Hz), about 16 MB, under the 25 MB limit. The seeds were chosen so that
# both measured outcomes (success and failure) occur in each task (pancake 6 / 6, pizza 5 / 3,
# re-recorded 2026-12-18 on this project's machine: schema 3, with each episode's world,
# demonstrator, platform facts and file stamps in meta.json). Re-running it completes a partial sample and rewrites nothing; after a change to
# the simulation or the recorder, remove data/sample first to record it anew.
set -euo pipefail
cd "$(dirname "$0")/.."
vrdemo=".venv/bin/vrdemo"
"$vrdemo" record pancake -n 12 --seed 1 --out data/sample --jobs 2
"$vrdemo" record pizza -n 8 --seed 1 --out data/sample --jobs 2
du -sh data/sample
