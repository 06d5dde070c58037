transray_sc_bench(NAME t800_bench SOURCES t800_bench.cpp LIBS transray_hw_t800
  CASES clock_periods high_preempts_low high_runs_until_it_blocks timeslicing
        soft_rendezvous_timing soft_rendezvous_writer_first alt_with_timeout
        memory_cost precision_cost calibration_mix quantum_effect memory_is_finite
        firmware_error_stops_simulation host_speed)
