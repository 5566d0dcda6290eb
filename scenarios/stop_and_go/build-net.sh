#!/usr/bin/env bash
# Rebuilds freeway.net.xml and freeway_slow_neck.net.xml (the one-IDM variant's) from the plain XML with
# SUMO 1.15's netconvert (the committed nets are the output).
set -euo pipefail
cd "$(dirname "$0")"
for net in freeway freeway_slow_neck; do
  netconvert --node-files freeway.nod.xml --edge-files "$net.edg.xml" --connection-files freeway.con.xml \
    --output-file "$net.net.xml" --no-turnarounds true --offset.disable-normalization true \
    --default.lanewidth 3.5 --junctions.corner-detail 5 --junctions.limit-turn-speed -1 \
    --no-warnings true --output.street-names false --seed 1
done
