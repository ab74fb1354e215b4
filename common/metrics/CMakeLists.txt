exo_library(exo_metrics SOURCES tracking_metrics.cpp latency_histogram.cpp)
