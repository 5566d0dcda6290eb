add_library(aida_test_util INTERFACE)
add_library(aida::test_util ALIAS aida_test_util)
target_include_directories(aida_test_util INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(aida_test_util INTERFACE aida::interaction GTest::gtest)

aida_add_test(core_test SOURCES estimation/core/atomic_file_test.cc estimation/core/csv_table_test.cc estimation/core/child_process_test.cc
              LIBS aida::core GTest::gmock)
aida_add_test(geometry_test SOURCES estimation/geometry/frenet_path_test.cc estimation/geometry/polygon_test.cc estimation/geometry/polyline_test.cc
              LIBS aida::geometry)
aida_add_test(features_test SOURCES estimation/features/car_following_features_test.cc
              LIBS aida::features Ceres::ceres)
aida_add_test(interaction_test SOURCES estimation/interaction/track_csv_test.cc estimation/interaction/lanelet_map_test.cc
              estimation/interaction/ngsim_test.cc estimation/interaction/highd_test.cc
              LIBS aida::interaction)
aida_add_test(preprocess_test SOURCES estimation/preprocess/preprocess_test.cc estimation/preprocess/dataset_test.cc
              estimation/preprocess/merge_classifier_test.cc estimation/preprocess/scenario_config_test.cc
              estimation/preprocess/vehicle_split_test.cc estimation/preprocess/trajectory_smoothing_test.cc
              estimation/preprocess/recorded_leads_test.cc
              LIBS aida::preprocess aida::test_util)
aida_add_test(cli_test SOURCES tools/aida_cli_test.cc LIBS aida::core aida::model_io aida::test_util fmt::fmt LABELS integration)
target_compile_definitions(cli_test PRIVATE AIDA_BINARY="$<TARGET_FILE:aida>")
add_dependencies(cli_test aida)
aida_add_test(slurm_executor_test SOURCES tools/slurm_executor_test.cc LIBS aida::core aida::test_util GTest::gmock LABELS integration slurm SERIAL)
target_compile_definitions(slurm_executor_test PRIVATE AIDA_BINARY="$<TARGET_FILE:aida>" AIDA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(slurm_executor_test aida)
aida_add_test(idm_recovery_test SOURCES tools/idm_recovery_test.cc LIBS aida::core aida::model_io aida::test_util LABELS integration)
target_compile_definitions(idm_recovery_test PRIVATE AIDA_BINARY="$<TARGET_FILE:aida>")
add_dependencies(idm_recovery_test aida)

if(AIDA_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()

aida_add_test(recorder_test SOURCES plugin/recorder/lanelet_export_test.cc plugin/recorder/driver_population_test.cc
              LIBS aida::recorder)
aida_add_test(generator_test SOURCES plugin/recorder/generator_test.cc LIBS aida::recorder LABELS integration)

aida_add_test(models_test SOURCES estimation/models/action_gmm_test.cc estimation/models/idm_test.cc
              estimation/models/mlp_test.cc estimation/models/bc_rnn_test.cc LIBS aida::training Ceres::ceres)
aida_add_test(training_test SOURCES estimation/training/trainer_test.cc estimation/training/aida_trainer_test.cc
              estimation/training/aida_demonstration_edit_test.cc
              LIBS aida::training aida::test_util)
aida_add_test(model_io_test SOURCES estimation/model_io/model_file_test.cc LIBS aida::model_io)
aida_add_test(agent_test SOURCES estimation/models/agent_test.cc LIBS aida::models aida::test_util)
aida_add_test(aida_model_test SOURCES estimation/models/aida_model_test.cc LIBS aida::models aida::test_util Ceres::ceres)
aida_add_test(aida_edit_test SOURCES estimation/models/aida_edit_test.cc LIBS aida::models)
aida_add_test(evaluation_test SOURCES estimation/evaluation/statistics_test.cc estimation/evaluation/offline_test.cc
              LIBS aida::evaluation)
aida_add_test(frenet_sim_test SOURCES plugin/frenet_sim/frenet_simulator_test.cc LIBS aida::frenet_sim aida::preprocess aida::test_util)

aida_add_test(sumo_select_waker_test SOURCES plugin/sumo/select_waker_test.cc LIBS aida::sumo_bridge)
aida_add_test(sumo_safety_test SOURCES plugin/sumo/safety_test.cc LIBS aida::sumo_safety aida::core)
aida_add_test(sumo_core_test SOURCES plugin/sumo/controller_core_test.cc LIBS aida::sumo_core aida::test_util GTest::gmock)
aida_add_test(sumo_controller_test SOURCES plugin/sumo/agent_controller_test.cc LIBS aida::sumo_controller aida::test_util fmt::fmt
              ${SUMOCPP_LIBRARY} LABELS integration)
# SUMO itself is this test's oracle: it drives the leads and reads positions through libsumo directly.
target_include_directories(sumo_controller_test SYSTEM PRIVATE ${SUMOCPP_INCLUDE_DIR})
aida_add_test(sumo_replay_test SOURCES plugin/sumo/sumo_replay_test.cc LIBS aida::sumo_controller aida::test_util LABELS integration)
aida_add_test(sumo_network_test SOURCES plugin/sumo/lanelet_to_sumo_test.cc
              LIBS aida::sumo_network aida::recorder LABELS integration)
aida_add_test(aida_sumo_cli_test SOURCES tools/aida_sumo_cli_test.cc LIBS aida::core aida::model_io aida::test_util LABELS integration)
target_compile_definitions(aida_sumo_cli_test PRIVATE AIDA_BINARY="$<TARGET_FILE:aida>" AIDA_SUMO_BINARY="$<TARGET_FILE:aida-sumo>"
                           AIDA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(aida_sumo_cli_test aida aida-sumo)
aida_add_test(dds_publisher_test SOURCES plugin/dds/dds_publisher_test.cc LIBS aida::dds aida_monitor_core aida::test_util LABELS integration dds)
aida_add_test(full_disk_test SOURCES tools/full_disk_test.cc LIBS aida::core aida::model_io aida::test_util LABELS integration)
target_compile_definitions(full_disk_test PRIVATE AIDA_BINARY="$<TARGET_FILE:aida>" AIDA_SUMO_BINARY="$<TARGET_FILE:aida-sumo>"
                           AIDA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(full_disk_test aida aida-sumo)
aida_add_test(lockstep_child_test SOURCES tools/lockstep_child_test.cc ${PROJECT_SOURCE_DIR}/tools/aida-sumo/lockstep_child.cc LIBS aida::core GTest::gmock)
target_include_directories(lockstep_child_test PRIVATE ${PROJECT_SOURCE_DIR}/tools/aida-sumo)
aida_add_test(sequence_loss_test SOURCES tools/sequence_loss_test.cc LIBS aida::core)
target_include_directories(sequence_loss_test PRIVATE ${PROJECT_SOURCE_DIR}/tools)
aida_add_test(dds_streaming_test SOURCES tools/dds_streaming_test.cc LIBS aida::core aida::model_io aida::test_util LABELS integration
              SERIAL)
target_compile_definitions(dds_streaming_test PRIVATE AIDA_SUMO_BINARY="$<TARGET_FILE:aida-sumo>" AIDA_BINARY="$<TARGET_FILE:aida>"
                           AIDA_MONITOR_BINARY="$<TARGET_FILE:aida-monitor>" AIDA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(dds_streaming_test aida aida-sumo aida-monitor)

if(AIDA_FUZZ)
  add_subdirectory(fuzz)
endif()
