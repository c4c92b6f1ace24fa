ldst_add_test(plot_test LABEL unit
              SOURCES plot_test.cpp polyline_test.cpp svg_text_test.cpp ticks_test.cpp
                      ${PROJECT_SOURCE_DIR}/tests/support/xml_check.cpp xml_check_test.cpp
              DEPS ldst_plot)
