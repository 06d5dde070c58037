# Link testbenches: one executable per bench, every case its own ctest entry.
transray_sc_bench(NAME link_throughput_test SOURCES link_throughput_test.cpp
  LIBS transray_hw_link
  CASES os_uni_10 os_uni_20 os_bidir_10 os_bidir_20 ds_uni_credit ds_bidir_credit
        ds_small_buffer_stalls)
transray_sc_bench(NAME link_fault_test SOURCES link_fault_test.cpp
  LIBS transray_hw_link
  CASES ds_credit_exhaustion_message ds_credit_exhaustion_character ds_credit_exhaustion_bit
        ds_parity_error_detected ds_parity_error_in_data ds_disconnect_detected
        ds_idle_no_disconnect os_framing_error_detected fault_injection_needs_bit_level
        os_arrival_notice_message os_arrival_notice_character os_arrival_notice_bit
        ds_arrival_notice_message ds_arrival_notice_character ds_arrival_notice_bit
        os_two_senders_one_end_message ds_two_senders_one_end_character)
transray_sc_bench(NAME link_agree_test SOURCES link_agree_test.cpp
  LIBS transray_hw_link
  CASES os_1_byte os_7_bytes_hops2 os_1000_bytes os_both_ways_hops0 os_both_ways_hops2_chunks
        ds_1_byte ds_7_bytes_hops2 ds_1000_bytes ds_both_ways_hops0 ds_both_ways_hops2_chunks
        ds_inexact_bit_period ds_long_both_ways os_long_both_ways ds_late_receivers
        os_late_receivers os_frames_zero_length_calls os_reverse_starts_mid_message
        os_receiver_late_by_a_fraction os_frames_with_pauses os_both_ways_offsets
        ds_notice_after_early_receive ds_receive_at_an_arrival_instant ds_frames_both_ways_scripted
        os_notice_after_early_receive os_receive_at_an_arrival_instant os_frames_both_ways_scripted)
# bench-link end to end (runs the transray executable).
add_test(NAME link_bench_cli
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/bench_link_cli_test.sh $<TARGET_FILE:transray>)
set_tests_properties(link_bench_cli PROPERTIES TIMEOUT 120)
# The whole machine at the three fidelities (same simulated time and transfer journal).
add_test(NAME link_machine_agree
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/machine_agree_test.sh $<TARGET_FILE:transray>
          ${PROJECT_SOURCE_DIR}/scenes/glass.nff ${PROJECT_SOURCE_DIR}/hw/configs/grid2x2.json)
set_tests_properties(link_machine_agree PROPERTIES TIMEOUT 300)
# OS closed-form runs against the stepped engine (plain C++, no kernel time).
transray_sc_bench(NAME link_closed_form_test SOURCES link_closed_form_test.cpp
  LIBS transray_hw_link
  CASES ray_frames_one_way reverse_traffic_mid_message late_receiver back_to_back_and_short
        random_scripts both_ways_offsets_and_lengths learned_periods_carry_over
        run_tail_with_a_long_ack_delay)
# DS one-way jumps against the stepped engine (plain C++, no kernel time).
transray_sc_bench(NAME link_ds_closed_form_test SOURCES link_ds_closed_form_test.cpp
  LIBS transray_hw_link
  CASES ray_frames_one_way message_sizes late_receivers reverse_traffic_mid_run
        back_to_back_and_credit_bound random_scripts tie_sweep)
