add_executable(aida-monitor main.cc subscriber.cc plot.cc)
target_link_libraries(aida-monitor PRIVATE aida::dds aida::core CLI11::CLI11 fmt::fmt aida::compile_options)
target_include_directories(aida-monitor PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
