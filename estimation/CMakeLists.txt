# Estimation: ingestion, preprocessing, model maths (shared with the plugin), training and evaluation.

# The code version (core/code_version.h), regenerated at every build; rewritten only when it changes.
set(aida_code_version_source ${CMAKE_CURRENT_BINARY_DIR}/code_version.cc)
add_custom_target(aida_code_version
                  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUTPUT=${aida_code_version_source}
                          -DPROJECT_VERSION=${PROJECT_VERSION} -P ${PROJECT_SOURCE_DIR}/cmake/WriteCodeVersion.cmake
                  BYPRODUCTS ${aida_code_version_source}
                  COMMENT "code version")
add_library(aida_core core/atomic_file.cc core/child_process.cc core/csv_table.cc core/progress.cc ${aida_code_version_source})
add_library(aida::core ALIAS aida_core)
add_dependencies(aida_core aida_code_version)
target_include_directories(aida_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(aida_core PUBLIC nlohmann_json::nlohmann_json PRIVATE aida::compile_options)

add_library(aida_geometry geometry/polygon.cc geometry/polyline.cc geometry/frenet_path.cc)
add_library(aida::geometry ALIAS aida_geometry)
target_include_directories(aida_geometry PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(aida_geometry PUBLIC Eigen3::Eigen PRIVATE aida::compile_options)

# Car-following features: header-only maths used by preprocessing, the simulator and the SUMO bridge.
add_library(aida_features INTERFACE)
add_library(aida::features ALIAS aida_features)
target_include_directories(aida_features INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})

add_library(aida_interaction interaction/track_csv.cc interaction/utm_projector.cc interaction/lanelet_map.cc
                             interaction/interaction_writer.cc interaction/converted_scenario.cc
                             interaction/band_limited_resampling.cc interaction/ngsim_reader.cc interaction/ngsim_convert.cc
                             interaction/highd_reader.cc interaction/highd_convert.cc)
add_library(aida::interaction ALIAS aida_interaction)
target_link_libraries(aida_interaction PUBLIC aida::core aida::geometry PRIVATE pugixml::pugixml PROJ::proj fmt::fmt
                                       aida::compile_options)

# Everything that calls Ceres (the merge filter and the IDM fit): a shared library for baseline x86-64 that
# exports only our API, so Ceres' Eigen instantiations never meet the x86-64-v3 ones of the rest
# (cmake/AidaCompileOptions.cmake explains why).
add_library(aida_ceres_fits SHARED preprocess/merge_classifier.cc training/idm_fit.cc)
add_library(aida::ceres_fits ALIAS aida_ceres_fits)
target_include_directories(aida_ceres_fits PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(aida_ceres_fits PUBLIC Eigen3::Eigen PRIVATE Ceres::ceres aida::warnings aida::baseline_eigen)
target_link_options(aida_ceres_fits PRIVATE -Wl,--exclude-libs,ALL
                    -Wl,--version-script=${CMAKE_CURRENT_SOURCE_DIR}/ceres_fits.map)
# Every symbol resolved at link time, except in clang's sanitizer builds: there the sanitizer runtime is
# linked into the executables only, so a shared library's references to it stay open until load.
if(NOT (AIDA_SANITIZE AND CMAKE_CXX_COMPILER_ID STREQUAL "Clang"))
  target_link_options(aida_ceres_fits PRIVATE -Wl,--no-undefined)
endif()
set_target_properties(aida_ceres_fits PROPERTIES LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/ceres_fits.map)

# The data layer below training and the closed loop: the dataset file (DATASET_FORMAT.md), the seeded
# choice of test episodes and the summary statistics (IQM, Welch's t-test; Boost.Math's Student t). No
# Ceres, no training: aida-sumo and the Frenet simulator link this, not aida::preprocess or aida::training.
add_library(aida_dataset preprocess/dataset.cc evaluation/test_episodes.cc evaluation/statistics.cc)
add_library(aida::dataset ALIAS aida_dataset)
target_link_libraries(aida_dataset PUBLIC aida::core aida::geometry nlohmann_json::nlohmann_json PRIVATE Boost::headers aida::compile_options)

add_library(aida_preprocess preprocess/lane_network.cc preprocess/scenario_config.cc
                            preprocess/preprocess.cc preprocess/vehicle_split.cc
                            preprocess/trajectory_smoothing.cc preprocess/recorded_leads.cc)
add_library(aida::preprocess ALIAS aida_preprocess)
target_link_libraries(aida_preprocess PUBLIC aida::dataset aida::interaction aida::features aida::ceres_fits nlohmann_json::nlohmann_json
                                      PRIVATE fmt::fmt aida::compile_options)

# Model maths (Eigen only): shared with the closed loop.
add_library(aida_models models/action_gmm.cc models/mlp.cc models/gru.cc models/bc_rnn.cc models/agent.cc
                        models/aida_plan.cc models/aida_objective.cc models/aida_agent.cc
                        models/aida_inspection.cc models/aida_edit.cc)
add_library(aida::models ALIAS aida_models)
target_include_directories(aida_models PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(aida_models PUBLIC Eigen3::Eigen aida::features PRIVATE aida::compile_options)

# Model files and the shared discretisation: what the closed loop loads (no training code).
add_library(aida_model_io model_io/discretisation.cc model_io/model_file.cc model_io/agent_factory.cc)
add_library(aida::model_io ALIAS aida_model_io)
target_link_libraries(aida_model_io PUBLIC aida::models aida::core PRIVATE fmt::fmt aida::compile_options)

# Training: optimisers and trainers (the Ceres fits are in aida::ceres_fits above).
add_library(aida_training training/training_data.cc training/bc_mlp_trainer.cc
                          training/aida_trainer.cc training/aida_demonstration_edit.cc)
add_library(aida::training ALIAS aida_training)
target_link_libraries(aida_training PUBLIC aida::model_io aida::preprocess aida::ceres_fits PRIVATE fmt::fmt aida::compile_options)

# Evaluation: offline prediction of trained models (the statistics and test episodes are in aida::dataset).
add_library(aida_evaluation evaluation/offline.cc)
add_library(aida::evaluation ALIAS aida_evaluation)
target_link_libraries(aida_evaluation PUBLIC aida::dataset aida::core aida::models aida::training PRIVATE aida::compile_options)
