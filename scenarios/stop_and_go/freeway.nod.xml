<?xml version="1.0" encoding="UTF-8"?>
<!-- A straight eastbound freeway with a lane drop: two lanes for 2 km, then one lane (the bottleneck that
     makes stop-and-go waves run upstream through the recorded region, 50-450 m before the drop). -->
<nodes>
  <node id="W" x="0"    y="0"/>
  <node id="B" x="2000" y="0"/>
  <node id="E" x="3000" y="0"/>
</nodes>
