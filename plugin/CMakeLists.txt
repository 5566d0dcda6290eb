# Closed loop and SUMO side: the libsumo bridge (the only code that includes <libsumo/...>), the scenario
# recorder behind `aida generate`, and (later) the Frenet simulator, controller and DDS publisher.

find_library(SUMOCPP_LIBRARY NAMES sumocpp REQUIRED)
find_path(SUMOCPP_INCLUDE_DIR NAMES libsumo/libsumo.h REQUIRED)

add_library(aida_sumo_bridge sumo/sumo_session.cc)
add_library(aida::sumo_bridge ALIAS aida_sumo_bridge)
target_include_directories(aida_sumo_bridge PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(aida_sumo_bridge SYSTEM PRIVATE ${SUMOCPP_INCLUDE_DIR})
target_link_libraries(aida_sumo_bridge PUBLIC aida::geometry PRIVATE aida::core ${SUMOCPP_LIBRARY} aida::compile_options)

# lanelet2 map -> SUMO network through netconvert (an external program; no libsumo here).
add_library(aida_sumo_network sumo/lanelet_to_sumo.cc sumo/netconvert.cc sumo/straight_network.cc)
add_library(aida::sumo_network ALIAS aida_sumo_network)
target_include_directories(aida_sumo_network PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(aida_sumo_network PUBLIC aida::interaction PRIVATE aida::core pugixml::pugixml fmt::fmt aida::compile_options)

add_library(aida_recorder recorder/lanelet_export.cc recorder/region_recorder.cc recorder/scenario_spec.cc
                          recorder/driver_population.cc recorder/generator.cc)
add_library(aida::recorder ALIAS aida_recorder)
target_include_directories(aida_recorder PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(aida_recorder PUBLIC aida::interaction aida::sumo_bridge nlohmann_json::nlohmann_json
                                    PRIVATE aida::compile_options)

# The paper's single-agent Frenet simulator (online evaluation): model maths and features only, no SUMO.
add_library(aida_frenet_sim frenet_sim/frenet_simulator.cc)
add_library(aida::frenet_sim ALIAS aida_frenet_sim)
target_include_directories(aida_frenet_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(aida_frenet_sim PUBLIC aida::models aida::preprocess PRIVATE aida::geometry aida::compile_options)

# Trained agents drive SUMO vehicles (aida-sumo and the embedding API), and the test-track networks.
add_library(aida_sumo_controller sumo/agent_controller.cc sumo/sumo_replay.cc)
add_library(aida::sumo_controller ALIAS aida_sumo_controller)
target_include_directories(aida_sumo_controller PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(aida_sumo_controller SYSTEM PUBLIC ${SUMOCPP_INCLUDE_DIR})
target_link_libraries(aida_sumo_controller PUBLIC aida::sumo_bridge aida::sumo_network aida::model_io aida::features aida::frenet_sim ${SUMOCPP_LIBRARY}
                                           PRIVATE aida::core fmt::fmt aida::compile_options)
