#pragma once
// lds-tracker's typed RAII layer over the Cyclone DDS C API. Errors are ldst::Status values;
// nothing here throws across the component boundary.
//
//   auto participant = bus::Participant::Create();                       // CYCLONEDDS_URI
//   auto topic  = bus::Topic<ldst_Observation>::Create(*participant);     // "ldst/Observation"
//   auto reader = bus::Reader<ldst_Observation>::Create(*participant, *topic);
//   auto cond   = bus::ReadCondition::Create(*reader);
//   auto stop   = bus::ShutdownSignal::Install(*participant);
//   auto ws     = bus::WaitSet::Create(*participant);
//   ws->Attach(*cond, 1); ws->Attach((*stop)->guard(), 0);
//   while (!(*stop)->requested()) { ws->Wait(1s); for (auto& o : *reader->Take()) ...; }

#include "bus/endpoint.hpp"
#include "bus/entity.hpp"
#include "bus/qos.hpp"
#include "bus/shutdown.hpp"
#include "bus/status.hpp"
#include "bus/strings.hpp"
#include "bus/topics.hpp"
#include "bus/tracker_partition.hpp"
#include "bus/traits.hpp"
#include "bus/waitset.hpp"
