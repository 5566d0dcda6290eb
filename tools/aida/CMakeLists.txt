add_executable(aida main.cc generate_command.cc preprocess_command.cc train_command.cc inspect_command.cc evaluate_command.cc)
target_link_libraries(aida PRIVATE aida::preprocess aida::recorder aida::training aida::evaluation aida::frenet_sim CLI11::CLI11 fmt::fmt aida::compile_options)
