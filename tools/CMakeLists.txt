# Shared by the programs: the common main, the belief heat maps and the child-process job pool.
add_library(aida_tool_common STATIC common/belief_heat_maps.cc common/job_pool.cc common/job_plan.cc common/run_summary.cc common/slurm.cc)
target_include_directories(aida_tool_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(aida_tool_common PUBLIC aida::core CLI11::CLI11 fmt::fmt PRIVATE aida::compile_options)
add_subdirectory(aida)
add_subdirectory(aida-sumo)
add_subdirectory(aida-monitor)
