ldst_add_library(ldst_sim SOURCES scenario.cpp simulator.cpp network_scenario.cpp knock_scenario.cpp association_score.cpp DEPS ldst_model)
