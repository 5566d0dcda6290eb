# Google Benchmark programs (built with the tests, run by hand: they measure, they do not assert).
add_executable(bench_ingestion ingestion_bench.cc)
target_link_libraries(bench_ingestion PRIVATE aida::preprocess aida::test_util benchmark::benchmark aida::compile_options)

add_executable(bench_training training_bench.cc)
target_link_libraries(bench_training PRIVATE aida::training benchmark::benchmark aida::compile_options)

add_executable(bench_agents agent_bench.cc)
target_link_libraries(bench_agents PRIVATE aida::models aida::frenet_sim aida::test_util benchmark::benchmark aida::compile_options)
