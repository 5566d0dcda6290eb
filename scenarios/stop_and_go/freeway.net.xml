<?xml version="1.0" encoding="UTF-8"?>

<!-- generated on 2026-12-15 04:35:36 by Eclipse SUMO netconvert Version 1.15.0
<configuration xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/netconvertConfiguration.xsd">

    <input>
        <node-files value="freeway.nod.xml"/>
        <edge-files value="freeway.edg.xml"/>
        <connection-files value="freeway.con.xml"/>
    </input>

    <output>
        <output-file value="freeway.net.xml"/>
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
        <lane id=":B_0_0" index="0" speed="25.00" length="8.48" width="3.50" shape="1996.00,-5.25 1998.48,-4.70 2000.00,-3.50 2001.52,-2.30 2004.00,-1.75"/>
        <lane id=":B_0_1" index="1" speed="25.00" length="8.48" width="3.50" shape="1996.00,-1.75 2004.00,-1.75"/>
    </edge>

    <edge id="neck" from="B" to="E" priority="-1">
        <lane id="neck_0" index="0" speed="25.00" length="996.00" width="3.50" shape="2004.00,-1.75 3000.00,-1.75"/>
    </edge>
    <edge id="up" from="W" to="B" priority="-1">
        <lane id="up_0" index="0" speed="25.00" length="1996.00" width="3.50" shape="0.00,-5.25 1996.00,-5.25"/>
        <lane id="up_1" index="1" speed="25.00" length="1996.00" width="3.50" shape="0.00,-1.75 1996.00,-1.75"/>
    </edge>

    <junction id="B" type="priority" x="2000.00" y="0.00" incLanes="up_0 up_1" intLanes=":B_0_0 :B_0_1" shape="2004.00,0.00 2004.00,-3.50 2000.96,-4.41 1999.04,-6.09 1997.81,-6.74 1996.00,-7.00 1996.00,0.00">
        <request index="0" response="10" foes="10" cont="0"/>
        <request index="1" response="00" foes="01" cont="0"/>
    </junction>
    <junction id="E" type="dead_end" x="3000.00" y="0.00" incLanes="neck_0" intLanes="" shape="3000.00,-3.50 3000.00,0.00"/>
    <junction id="W" type="dead_end" x="0.00" y="0.00" incLanes="" intLanes="" shape="0.00,0.00 0.00,-7.00"/>

    <connection from="up" to="neck" fromLane="0" toLane="0" via=":B_0_0" dir="s" state="m"/>
    <connection from="up" to="neck" fromLane="1" toLane="0" keepClear="0" via=":B_0_1" dir="s" state="M"/>

    <connection from=":B_0" to="neck" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":B_0" to="neck" fromLane="1" toLane="0" dir="s" state="M"/>

</net>
