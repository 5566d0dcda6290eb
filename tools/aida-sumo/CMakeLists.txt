# No training code and no Ceres: the data it needs (datasets, test episodes, statistics) is aida::dataset.
add_executable(aida-sumo main.cc run_command.cc replay_command.cc bench_command.cc lockstep_child.cc study_command.cc streaming.cc gui_view.cc)
target_link_libraries(aida-sumo PRIVATE aida::sumo_controller aida::dds aida::dataset aida_tool_common CLI11::CLI11 fmt::fmt aida::compile_options)
