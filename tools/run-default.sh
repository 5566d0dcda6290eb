#!/usr/bin/env bash
# The main job on the embedded default scenario: install what is missing, build, generate the SUMO
# recording in the INTERACTION layout, preprocess it into the car-following dataset, fit the action
# discretisation, train the IDM and BC-MLP baselines and AIDA (seed 0), export AIDA's interpretability data,
# and evaluate the three models offline (MAE IQM) and online in the Frenet simulator (ADE IQM, collisions).
# Outputs under out/ (override with AIDA_OUT). Later stages (seeds, statistics, figures, report) join here.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/install-deps.sh
build_dir=${AIDA_BUILD_DIR:-build}
out=${AIDA_OUT:-out}
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build_dir" --parallel "$(nproc)" --target aida
aida="$build_dir/tools/aida/aida"
scenario=AIDA_Merging_ZS
"$aida" generate --scenario scenarios/merging_zs/scenario.json --out "$out/data" --seed 1
"$aida" preprocess --interaction-root "$out/data" --scenario "$scenario" \
  --config "$out/data/maps/$scenario.preprocess.json" --out "$out/dataset/$scenario.aidads" --seed 0
models="$out/models"
"$aida" discretise --data "$out/dataset/$scenario.aidads" --out "$models/discretisation.json" --seed 0
"$aida" train --model idm --data "$out/dataset/$scenario.aidads" --discretisation "$models/discretisation.json" \
  --seed 0 --out "$models/idm-seed0.json"
"$aida" train --model bc-mlp --data "$out/dataset/$scenario.aidads" --discretisation "$models/discretisation.json" \
  --seed 0 --out "$models/bc-mlp-seed0.json"
"$aida" train --model aida --data "$out/dataset/$scenario.aidads" --discretisation "$models/discretisation.json" \
  --seed 0 --out "$models/aida-seed0.json"
"$aida" inspect --model "$models/aida-seed0.json" --data "$out/dataset/$scenario.aidads" --out "$out/inspect/aida-seed0"
"$aida" evaluate offline --data "$out/dataset/$scenario.aidads" --model "$models/idm-seed0.json" \
  --model "$models/bc-mlp-seed0.json" --model "$models/aida-seed0.json" --out "$out/evaluation" --seed 0
"$aida" evaluate online --data "$out/dataset/$scenario.aidads" --model "$models/idm-seed0.json" \
  --model "$models/bc-mlp-seed0.json" --model "$models/aida-seed0.json" --out "$out/evaluation" --seed 0
