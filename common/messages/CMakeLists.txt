#Core types <->DDS topic types.
ldst_add_library(ldst_messages SOURCES messages.cpp observation_screen.cpp DEPS ldst_bus ldst_model fmt::fmt)
