transray_sc_bench(NAME display_bench SOURCES display_bench.cpp LIBS transray_hw_display
  CASES frame_buffer_png frame_buffer_errors display_switch_select polling_pixel_by_pixel
        polling_blocks_of_16 polling_rows polling_rows_one_link)
