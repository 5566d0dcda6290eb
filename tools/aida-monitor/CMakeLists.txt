add_executable(aida-monitor main.cc subscriber.cc plot.cc)
target_link_libraries(aida-monitor PRIVATE aida::dds aida::core aida_tool_common CLI11::CLI11 fmt::fmt aida::compile_options)
