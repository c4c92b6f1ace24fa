ldst_add_test(io_test LABEL unit
  SOURCES csv_test.cpp sightings_csv_test.cpp json_test.cpp number_text_test.cpp config_reader_test.cpp
          reconnect_backoff_test.cpp
  DEPS ldst_io)
