<?xml version="1.0" encoding="UTF-8"?>

<!-- generated on 2026-12-15 06:00:53 by Eclipse SUMO netconvert Version 1.15.0
<configuration xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/netconvertConfiguration.xsd">

    <input>
        <node-files value="freeway.nod.xml"/>
        <edge-files value="freeway_one_lane.edg.xml"/>
    </input>

    <output>
        <output-file value="freeway_one_lane.net.xml"/>
        <output.street-names value="false"/>
    </output>

    <processing>
        <offset.disable-normalization value="true"/>
    </processing>

    <building_defaults>
        <default.lanewidth value="3.5"/>
    </building_defaults>

    <junctions>
        <no-turnarounds value="true"/>
        <junctions.corner-detail value="5"/>
        <junctions.limit-turn-speed value="-1"/>
    </junctions>

    <report>
        <no-warnings value="true"/>
    </report>

    <random_number>
        <seed value="1"/>
    </random_number>

</configuration>
-->

<net version="1.9" junctionCornerDetail="5" xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/net_file.xsd">

    <location netOffset="0.00,0.00" convBoundary="0.00,0.00,3000.00,0.00" origBoundary="0.00,0.00,3000.00,0.00" projParameter="!"/>

    <edge id=":B_0" function="internal">
        <lane id=":B_0_0" index="0" speed="16.50" length="0.10" width="3.50" shape="2000.00,-1.75 2000.00,-1.75"/>
    </edge>

    <edge id="neck" from="B" to="E" priority="-1">
        <lane id="neck_0" index="0" speed="8.00" length="1000.00" width="3.50" shape="2000.00,-1.75 3000.00,-1.75"/>
    </edge>
    <edge id="up" from="W" to="B" priority="-1">
        <lane id="up_0" index="0" speed="25.00" length="2000.00" width="3.50" shape="0.00,-1.75 2000.00,-1.75"/>
    </edge>

    <junction id="B" type="priority" x="2000.00" y="0.00" incLanes="up_0" intLanes=":B_0_0" shape="2000.00,0.00 2000.00,-3.50 2000.00,0.00">
        <request index="0" response="0" foes="0" cont="0"/>
    </junction>
    <junction id="E" type="dead_end" x="3000.00" y="0.00" incLanes="neck_0" intLanes="" shape="3000.00,-3.50 3000.00,0.00"/>
    <junction id="W" type="dead_end" x="0.00" y="0.00" incLanes="" intLanes="" shape="0.00,0.00 0.00,-3.50"/>

    <connection from="up" to="neck" fromLane="0" toLane="0" via=":B_0_0" dir="s" state="M"/>

    <connection from=":B_0" to="neck" fromLane="0" toLane="0" dir="s" state="M"/>

</net>
