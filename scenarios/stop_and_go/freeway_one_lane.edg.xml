<?xml version="1.0" encoding="UTF-8"?>
<edges>
  <!-- The one-IDM variant's road: one lane throughout, so that no lane change or merge ever moves a driver
       away from its car-following law. The last kilometre is limited to 8 m/s: the bottleneck. Its capacity
       for this IDM, max over v < 8 of v / (s_e(v) + l), is about 1380 veh/h. -->
  <edge id="up"   from="W" to="B" numLanes="1" speed="25.0"/>
  <edge id="neck" from="B" to="E" numLanes="1" speed="8.0"/>
</edges>
