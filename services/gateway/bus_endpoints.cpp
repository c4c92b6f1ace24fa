#include "gateway/bus_endpoints.hpp"

#include "base/status_macros.hpp"

namespace ldst::gateway {
namespace {

template <typename T>
Status CreateInbound(const bus::Participant& p, Inbound<T>* in, bool replay = false) {
  LDST_EMPLACE_OR_RETURN(in->topic, bus::Topic<T>::Create(p));
  if (replay) {
    LDST_EMPLACE_OR_RETURN(in->reader, bus::Reader<T>::CreateReplay(p, *in->topic));
  } else {
    LDST_EMPLACE_OR_RETURN(in->reader, bus::Reader<T>::Create(p, *in->topic));
  }
  return Status::Ok();
}

template <typename T>
Status CreateOutbound(const bus::Participant& p, Outbound<T>* out) {
  LDST_EMPLACE_OR_RETURN(out->topic, bus::Topic<T>::Create(p));
  LDST_EMPLACE_OR_RETURN(out->writer, bus::Writer<T>::Create(p, *out->topic));
  return Status::Ok();
}

}  // namespace

Status CreateGatewayBus(std::int64_t domain, GatewayBus* bus) {
  LDST_EMPLACE_OR_RETURN(bus->participant,
                         bus::Participant::Create(static_cast<dds_domainid_t>(domain)));
  const bus::Participant& p = *bus->participant;
  LDST_RETURN_IF_ERROR(CreateInbound(p, &bus->positions, /*replay=*/true));
  LDST_RETURN_IF_ERROR(CreateInbound(p, &bus->observations));
  LDST_RETURN_IF_ERROR(CreateInbound(p, &bus->calibrations));
  LDST_RETURN_IF_ERROR(CreateInbound(p, &bus->replies));
  LDST_RETURN_IF_ERROR(CreateInbound(p, &bus->status));
  LDST_RETURN_IF_ERROR(CreateOutbound(p, &bus->requests));
  LDST_RETURN_IF_ERROR(CreateOutbound(p, &bus->references));
  LDST_EMPLACE_OR_RETURN(bus->stop_guard, bus::GuardCondition::Create(p));
  LDST_EMPLACE_OR_RETURN(bus->waitset, bus::WaitSet::Create(p));
  const dds_entity_t readers[] = {bus->positions.reader->handle(),
                                  bus->observations.reader->handle(),
                                  bus->calibrations.reader->handle(), bus->replies.reader->handle(),
                                  bus->status.reader->handle()};
  dds_attach_t token = kStopToken + 1;
  for (dds_entity_t reader : readers) {
    Result<bus::ReadCondition> condition = bus::ReadCondition::Create(reader);
    if (!condition.ok()) return condition.status();
    LDST_RETURN_IF_ERROR(bus->waitset->Attach(*condition, token++));
    bus->conditions.push_back(std::move(condition).value());
  }
  return bus->waitset->Attach(*bus->stop_guard, kStopToken);
}

}  // namespace ldst::gateway
