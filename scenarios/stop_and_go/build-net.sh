#!/usr/bin/env bash
# Rebuilds freeway.net.xml (the mixed scenario's two lanes dropping to one) and freeway_one_lane.net.xml (the
# one-IDM variant's single lane) from the plain XML with SUMO 1.15's netconvert (the committed nets are the
# output).
set -euo pipefail
cd "$(dirname "$0")"
common=(--output.street-names false --no-turnarounds true --offset.disable-normalization true
  --default.lanewidth 3.5 --junctions.corner-detail 5 --junctions.limit-turn-speed -1 --no-warnings true --seed 1)
netconvert --node-files freeway.nod.xml --edge-files freeway.edg.xml --connection-files freeway.con.xml \
  --output-file freeway.net.xml "${common[@]}"
netconvert --node-files freeway.nod.xml --edge-files freeway_one_lane.edg.xml \
  --output-file freeway_one_lane.net.xml "${common[@]}"
