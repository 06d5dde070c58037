transray_sc_bench(NAME ctrlbus_bench SOURCES ctrlbus_bench.cpp LIBS transray_hw_ctrlbus
  CASES read_write_timing timing_parameters arbitration_fifo arbitration_fixed_priority
        arbitration_simultaneous bad_addresses bad_length same_phase_order_independent
        same_phase_reader_first trace_vcd timed_path_matches_b_transport)
