add_subdirectory(aida)
add_subdirectory(aida-sumo)
