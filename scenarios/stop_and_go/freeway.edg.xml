<?xml version="1.0" encoding="UTF-8"?>
<edges>
  <!-- 90 km/h; lanes spread to the right of the edge line (y < 0). -->
  <edge id="up"   from="W" to="B" numLanes="2" speed="25.0" spreadType="right"/>
  <edge id="neck" from="B" to="E" numLanes="1" speed="25.0" spreadType="right"/>
</edges>
