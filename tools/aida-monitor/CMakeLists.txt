# The monitor's reader side (DDS subscriber, recordings) is a library of its own, so the fuzz target
# (tests/fuzz) runs what `plot` runs and the publisher test subscribes as the monitor does.
add_library(aida_monitor_core STATIC subscriber.cc recorded_series.cc)
target_include_directories(aida_monitor_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(aida_monitor_core PUBLIC aida::dds aida_tool_common aida::core PRIVATE fmt::fmt aida::compile_options)

add_executable(aida-monitor main.cc plot.cc)
target_link_libraries(aida-monitor PRIVATE aida_monitor_core aida::dds aida::core aida_tool_common CLI11::CLI11 fmt::fmt aida::compile_options)
