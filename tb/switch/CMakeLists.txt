transray_sc_bench(NAME crossbar_bench SOURCES crossbar_bench.cpp LIBS transray_hw_switch
  CASES hop_delay_os_message hop_delay_os_character hop_delay_os_bit hop_delay_ds_message
        hop_delay_ds_bit reconfiguration_latency enquire_reset_disconnect
        arbitration_simultaneous arbitration_fifo arbitration_fixed_priority
        per_ray_bottleneck ports_72_and_out_of_range config_link_raw_bytes trace_signals
        load_balancing_transfer hop_delay_parameter trace_vcd fabric_host_cost
        receiver_follows_path per_ray_load_10ms per_ray_load_1ms per_ray_load_100us
        config_link_character config_link_bit)
