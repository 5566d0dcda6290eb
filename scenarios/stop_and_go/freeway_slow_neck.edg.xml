<?xml version="1.0" encoding="UTF-8"?>
<edges>
  <!-- The one-IDM variant's freeway: as freeway.edg.xml, but the single lane after the drop is limited to
       8 m/s, so that IDM drivers (who merge efficiently) still queue: its capacity, 1 / (T + (l + s0) / v),
       is about 1750 veh/h. -->
  <edge id="up"   from="W" to="B" numLanes="2" speed="25.0" spreadType="right"/>
  <edge id="neck" from="B" to="E" numLanes="1" speed="8.0" spreadType="right"/>
</edges>
