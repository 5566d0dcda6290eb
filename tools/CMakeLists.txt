add_subdirectory(aida)
add_subdirectory(aida-sumo)
add_subdirectory(aida-monitor)
