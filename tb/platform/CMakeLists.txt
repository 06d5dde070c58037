transray_unit_test(NAME platform_config SOURCES config_test.cpp LIBS transray_hw_platform_config)
target_include_directories(platform_config PRIVATE ${PROJECT_SOURCE_DIR}/tb)
# The stall check's suspects (plain data, no SystemC: its source is compiled in).
transray_unit_test(NAME platform_stall_suspects
  SOURCES stall_suspects_test.cpp ${PROJECT_SOURCE_DIR}/hw/platform/stall_suspects.cpp)
target_include_directories(platform_stall_suspects PRIVATE ${PROJECT_SOURCE_DIR}/hw ${PROJECT_SOURCE_DIR}/sw)
# The progress bar's line (plain C++: its source is compiled in).
transray_unit_test(NAME platform_progress_line
  SOURCES progress_line_test.cpp ${PROJECT_SOURCE_DIR}/hw/platform/progress_line.cpp)
target_include_directories(platform_progress_line PRIVATE ${PROJECT_SOURCE_DIR}/hw)
# The whole machine against the native renderer; one case per SystemC process.
if(TARGET transray_hw_platform)
  # Where the workers' time went, from made-up reports (no elaboration).
  transray_sc_bench(NAME platform_efficiency_breakdown SOURCES efficiency_breakdown_test.cpp
    LIBS transray_hw_platform CASES shares_from_the_spans clamped_to_the_frame_and_the_span control_polls_are_not_computing
          empty_report)
  transray_sc_bench(NAME platform_machine SOURCES machine_bench.cpp LIBS transray_hw_platform
    CASES distributed_1x1 distributed_2x2 distributed_4x4 distributed_8x8 farm_2x2 farm_one_chunk_2x2 farm_4x4
          shadow_cache_distributed_double_4x4 shadow_cache_farm_2x2 shadow_cache_origin_3x3
          boundary_3x3 boundary_double_4x4 eye_inside_scene_box adaptive_regions
          random_scene_refraction_3x3 random_scene_eye_inside_double_2x2 random_scene_axis_view_adaptive_4x4
          random_scene_farm_2x3 random_scene_tiny_2x2 random_scene_huge_double_4x4 utilisation_timeline_2x2
          one_router_per_node no_router_worker_routes no_router_4x4_without_switches farm_no_router_2x3_display one_buffer_per_class_1x4 plain_quantum_no_rewind sync_on_communication no_on_chip_ram_2x2 character_fidelity bit_fidelity ds_links
          mesh_4x4 mesh_folded_boundary_3x5 fifteen_subregions_3x5 blocked_4x4 mesh_blocked_no_router_3x3 mesh_one_router_adaptive_double_2x3
          display_spd_corners display_three_samples display_three_samples_as_sums display_pixel_replies
          display_sum_replies display_one_slot_a_poll collect_by_slot_4x4 launcher_collects_4x4 collect_window_4x4
          interleaved_launch_4x4 display_switch_beyond_72_ports display_polls_over_both_links
          display_polls_over_one_link switched_1x1 switched_1x2 switched_2x2 switched_boundary_3x3
          switched_random_double_4x4_fast_master switched_fullest_3x3 switched_both_ways_2x3
          display_more_links_than_workers_1x1)
  # The LBU's load balancing on a scene with one overloaded worker.
  transray_sc_bench(NAME platform_lbu SOURCES lbu_bench.cpp LIBS transray_hw_platform
    CASES lbu_cluster_2x2 lbu_cluster_4x4 lbu_cluster_nearest_mesh_4x4 lbu_cluster_adaptive_double_4x4 lbu_off_2x2 lbu_never_triggers_2x2
          lbu_disparity_unreachable_2x2 lbu_small_cache_2x2 lbu_cluster_character_2x2 lbu_cluster_bit_2x2
          lbu_cluster_ds_2x2 lbu_small_cache_shadow_cache_2x2)
  target_include_directories(platform_lbu PRIVATE ${PROJECT_SOURCE_DIR}/tb)
endif()
# The render command on the machine, end to end (PNG and stats against the native run's).
if(TARGET transray)
  add_test(NAME platform_render_cli
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/render_machine_cli_test.sh $<TARGET_FILE:transray>
            ${PROJECT_SOURCE_DIR}/scenes/glass.nff ${PROJECT_SOURCE_DIR}/hw/configs/grid2x2.json)
  # transray machine: description, effective JSON, traceable signals.
  add_test(NAME platform_machine_cli
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/machine_cli_test.sh $<TARGET_FILE:transray>
            ${PROJECT_SOURCE_DIR}/hw/configs ${PROJECT_SOURCE_DIR}/scenes/glass.nff)
  # OS and DS links at message and character fidelity finish the frame with the native image.
  add_test(NAME platform_link_matrix
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/link_matrix_test.sh $<TARGET_FILE:transray>
            ${PROJECT_SOURCE_DIR}/scenes/glass.nff ${PROJECT_SOURCE_DIR}/hw/configs/grid2x2.json)
  set_tests_properties(platform_link_matrix PROPERTIES TIMEOUT 600)
  # The same image, statistics and waveforms whatever order SystemC runs one instant's
  # processes in (debug.schedule_perturbation).
  add_test(NAME platform_schedule_perturbation
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/schedule_perturbation_test.sh $<TARGET_FILE:transray>
            ${PROJECT_SOURCE_DIR}/scenes ${PROJECT_SOURCE_DIR}/hw/configs)
  set_tests_properties(platform_schedule_perturbation PROPERTIES TIMEOUT 600)
endif()
