#!/usr/bin/env bash
# The main job on the embedded default scenario: install what is missing, build, generate the SUMO
# recording in the INTERACTION layout, preprocess it into the car-following dataset, run the paper's
# protocol (`aida paper`: IDM, BC-MLP, BC-RNN and AIDA over 3 seeds: training, offline and online
# evaluation, statistics, figures, report), then let the trained models drive in SUMO: AIDA behind replayed
# recorded leads, and each model as a 30 % share of the cars in mixed traffic on the default highway, with
# and without the safety envelope (`aida-sumo study`, out/sumo/study/study.md).
# The same protocol runs on the stop-and-go scenario (out/paper_stop_and_go/report.md), with the IDM also
# calibrated in closed loop (the variant idm-trajectory, `aida train --fit trajectory`). Outputs under out/ (override with AIDA_OUT); the report is
# out/paper/report.md. AIDA_SEEDS=15 runs the full protocol.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/install-deps.sh
build_dir=${AIDA_BUILD_DIR:-build}
out=${AIDA_OUT:-out}
seeds=${AIDA_SEEDS:-3}
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build_dir" --parallel "$(nproc)" --target aida aida-sumo
aida="$build_dir/tools/aida/aida"
aida_sumo="$build_dir/tools/aida-sumo/aida-sumo"
scenario=AIDA_Merging_ZS
dataset="$out/dataset/$scenario.aidads"
"$aida" generate --scenario scenarios/merging_zs/scenario.json --out "$out/data" --seed 1
"$aida" preprocess --interaction-root "$out/data" --scenario "$scenario" \
  --config "$out/data/maps/$scenario.preprocess.json" --out "$dataset" --seed 0
"$aida" paper --data "$dataset" --out "$out/paper" --seeds "$seeds"
models="$out/paper/runs"
"$aida_sumo" replay --data "$dataset" --model "$models/idm/seed0/idm-seed0.json" \
  --model "$models/aida/seed0/aida-seed0.json" --episodes 100 --out "$out/sumo/replay"
# Model editing (paper Sec. VI): AIDA with a near-crash state and an emergency brake, then the edited model
# in the same offline and online evaluation as the learned one.
edited="$out/edited/aida-seed0-edited.json"
"$aida" edit --model "$models/aida/seed0/aida-seed0.json" --data "$dataset" --out "$edited"
"$aida" evaluate offline -q --data "$dataset" --model "$edited" --out "$out/edited" --seed 0
"$aida" evaluate online --data "$dataset" --model "$edited" --out "$out/edited" --seed 0
# The second way of editing: the same added states, their dynamics and preferences learned from synthetic
# near-crash demonstrations by fine-tuning only them (estimation/training/aida_demonstration_edit.h).
demonstrated="$out/edited/aida-seed0-demonstrated.json"
"$aida" edit --method demonstration --model "$models/aida/seed0/aida-seed0.json" --data "$dataset" --out "$demonstrated"
"$aida" evaluate offline -q --data "$dataset" --model "$demonstrated" --out "$out/edited/demonstrated" --seed 0
"$aida" evaluate online --data "$dataset" --model "$demonstrated" --out "$out/edited/demonstrated" --seed 0
# The mixed-traffic safety table: every model (and the edited AIDA) at a 30 % share, without and with the
# safety envelope (assuming the vType's decel, as SUMO's drivers do, and its emergencyDecel), against SUMO
# alone (out/sumo/study/study.md).
"$aida_sumo" study -c scenarios/merging_zs/traffic.sumocfg --share 0.3 --end 900 --first-seed 1 --out "$out/sumo/study" \
  --safety none --safety envelope --safety envelope-emergency \
  --model "IDM=$models/idm/seed0/idm-seed0.json" --model "BC-MLP=$models/bc-mlp/seed0/bc-mlp-seed0.json" \
  --model "BC-RNN=$models/bc-rnn/seed0/bc-rnn-seed0.json" --model "AIDA=$models/aida/seed0/aida-seed0.json" \
  --model "AIDA-edited=$edited" --model "AIDA-demonstrated=$demonstrated"
# The same models without the envelope, with IDM's law driving wherever a car's observation lies outside its
# training data (--outside-support law): how much of the table is extrapolation (out/sumo/study-support-law).
"$aida_sumo" study -c scenarios/merging_zs/traffic.sumocfg --share 0.3 --end 900 --first-seed 1 --out "$out/sumo/study-support-law" \
  --safety none --outside-support law \
  --model "BC-MLP=$models/bc-mlp/seed0/bc-mlp-seed0.json" --model "BC-RNN=$models/bc-rnn/seed0/bc-rnn-seed0.json" \
  --model "AIDA=$models/aida/seed0/aida-seed0.json" --model "AIDA-edited=$edited" --model "AIDA-demonstrated=$demonstrated"
# The report with the SUMO study's table (every run is done: this only aggregates again).
"$aida" paper --data "$dataset" --out "$out/paper" --seeds "$seeds" --sumo-study "$out/sumo/study"
# The second embedded scenario: stop-and-go waves behind a lane drop, mixed drivers, tracking noise
# (scenarios/stop_and_go/); smoothed as real tracked data is, then the same protocol with its own report.
sg=AIDA_Stop_And_Go
sg_dataset="$out/dataset/$sg.aidads"
"$aida" generate --scenario scenarios/stop_and_go/scenario.json --out "$out/data_stop_and_go" --seed 1
"$aida" preprocess --interaction-root "$out/data_stop_and_go" --scenario "$sg" \
  --config "$out/data_stop_and_go/maps/$sg.preprocess.json" --smooth sema:0.5 --out "$sg_dataset" --seed 0
"$aida" paper --data "$sg_dataset" --out "$out/paper_stop_and_go" --seeds "$seeds" --models idm,idm-trajectory,bc-mlp,bc-rnn,aida
