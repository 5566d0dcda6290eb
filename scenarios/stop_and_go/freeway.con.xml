<?xml version="1.0" encoding="UTF-8"?>
<!-- Both lanes feed the single lane: a zipper merge at the drop. -->
<connections>
  <connection from="up" to="neck" fromLane="0" toLane="0"/>
  <connection from="up" to="neck" fromLane="1" toLane="0"/>
</connections>
