<?xml version="1.0" encoding="UTF-8"?>
<!-- Mixed traffic on the default highway for `aida-sumo run`: SUMO's own drivers (IDM and Krauss cars,
     trucks) on the scenario's four flows. Model-driven cars join through `aida-sumo run share` options
     (a seeded share of the passenger cars), or by giving a vType <param key="aida.model" value="..."/>. -->
<routes>
  <vTypeDistribution id="human">
    <vType id="car_idm" vClass="passenger" carFollowModel="IDM" accel="1.2" decel="1.8" emergencyDecel="9" tau="1.2" minGap="2"
           length="4.6" width="1.82" speedFactor="normc(1,0.1,0.8,1.2)" sigma="0" probability="0.5"/>
    <vType id="car_krauss" vClass="passenger" carFollowModel="Krauss" accel="1.5" decel="2.5" emergencyDecel="9" tau="1.0" sigma="0.4"
           minGap="2" length="4.6" width="1.82" speedFactor="normc(1,0.1,0.8,1.2)" probability="0.42"/>
    <vType id="truck" vClass="truck" carFollowModel="Krauss" accel="0.8" decel="2" emergencyDecel="9" sigma="0.3" minGap="2.5"
           length="10" width="2.45" maxSpeed="25" probability="0.08"/>
  </vTypeDistribution>
  <route id="wb_main" edges="wb_up wb_acc wb_down wb_neck"/>
  <route id="wb_ramp" edges="wb_ramp wb_acc wb_down wb_neck"/>
  <route id="eb_main" edges="eb_up eb_acc eb_down"/>
  <route id="eb_ramp" edges="eb_ramp eb_acc eb_down"/>
  <flow id="wb_main" type="human" route="wb_main" begin="0" end="3600" vehsPerHour="1200" departLane="random" departSpeed="max"/>
  <flow id="wb_ramp" type="human" route="wb_ramp" begin="0" end="3600" vehsPerHour="280" departLane="random" departSpeed="max"/>
  <flow id="eb_main" type="human" route="eb_main" begin="0" end="3600" vehsPerHour="1300" departLane="random" departSpeed="max"/>
  <flow id="eb_ramp" type="human" route="eb_ramp" begin="0" end="3600" vehsPerHour="250" departLane="random" departSpeed="max"/>
</routes>
