# tests for bench
perch_add_benchmark(dds_bench SOURCES dds_bench.cpp LIBS perch_dds)
