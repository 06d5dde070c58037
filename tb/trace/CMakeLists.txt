# Tracing service testbench (VCD selection, structure, closing, vcd2fst when installed).
transray_sc_bench(NAME trace_test SOURCES trace_test.cpp
  LIBS transray_hw_trace transray_hw_link
  CASES only_matching_signals unmatched_patterns nothing_unless_asked closed_on_exception vcd2fst_converts
        bad_input patterns)
