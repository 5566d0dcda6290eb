add_executable(aida-sumo main.cc run_command.cc replay_command.cc bench_command.cc study_command.cc streaming.cc gui_view.cc)
target_link_libraries(aida-sumo PRIVATE aida::sumo_controller aida::dds aida::evaluation aida::preprocess aida_tool_common CLI11::CLI11 fmt::fmt aida::compile_options)
