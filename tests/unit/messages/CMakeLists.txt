# common/messages: conversion of incoming bus samples (IncomingObservation, the AttitudeModel
# enum) and the observation screen (order, duplicates, gaps, restarts, clock bound, allow-list,
# tracker cap). No DDS.
ldst_add_test(ldst_messages_unit_tests LABEL unit TIMEOUT 60
  SOURCES messages_test.cpp
  DEPS ldst_messages ldst_service)
