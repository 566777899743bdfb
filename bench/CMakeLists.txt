# Google Benchmark suite (issue: neural runtime). Filled in with the layers and the network.
