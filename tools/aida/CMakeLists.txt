add_executable(aida main.cc generate_command.cc convert_command.cc preprocess_command.cc train_command.cc inspect_command.cc edit_command.cc evaluate_command.cc
                    paper_command.cc paper_task_command.cc sweep_command.cc paper_results.cc paper_figures.cc paper_report.cc paper_variants.cc)
target_link_libraries(aida PRIVATE aida::preprocess aida::recorder aida::training aida::evaluation aida::frenet_sim aida::dds aida_tool_common CLI11::CLI11 fmt::fmt aida::compile_options)
