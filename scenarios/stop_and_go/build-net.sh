#!/usr/bin/env bash
# Rebuilds freeway.net.xml from the plain XML with SUMO 1.15's netconvert (the committed net is the output).
set -euo pipefail
cd "$(dirname "$0")"
netconvert --node-files freeway.nod.xml --edge-files freeway.edg.xml --connection-files freeway.con.xml \
  --output-file freeway.net.xml --no-turnarounds true --offset.disable-normalization true \
  --default.lanewidth 3.5 --junctions.corner-detail 5 --junctions.limit-turn-speed -1 \
  --no-warnings true --output.street-names false --seed 1
