transray_sc_bench(NAME t800_bench SOURCES t800_bench.cpp LIBS transray_hw_t800
  CASES clock_periods busy_signal_edges high_preempts_low high_runs_until_it_blocks timeslicing
        soft_rendezvous_timing soft_rendezvous_writer_first alt_with_timeout
        memory_cost workspace_placement_prices_locals
        no_on_chip_ram_puts_every_workspace_external precision_cost calibration_mix quantum_effect outside_event_between_own_scheduling_points synchronise_brings_systemc_time_to_the_process rewinds_do_not_compound utilisation_follows_rewinds utilisation_bins_and_widening memory_is_finite
        firmware_error_stops_simulation host_speed
        many_processes round_robin_and_spawn_preemption spawn_between_runs)
# Hard channels over hw/link's link models.
transray_sc_bench(NAME t800_link_bench SOURCES t800_link_bench.cpp LIBS transray_hw_t800
  CASES hard_channel_transfer link_engagement_binned hard_channel_all_fidelities hard_channel_is_a_byte_stream link_dma_concurrent_with_cpu alt_on_link quantum_effect_over_links
        unbound_link_is_an_error same_results_as_native machine_host_speed
        coroutine_waits_and_link_blocks alt_after_buffered_receive)
