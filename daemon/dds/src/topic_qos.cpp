#include "softgrasp/dds/topic_qos.hpp"

#include <cmath>

namespace softgrasp::dds {

// The table is indexed by TopicId; keep the rows in enum order.
static_assert([] {
  for (std::size_t i = 0; i < kTopicTable.size(); ++i) {
    if (static_cast<std::size_t>(kTopicTable[i].id) != i) return false;
  }
  return true;
}());

namespace {
dds_duration_t to_duration(double seconds) {
  return seconds > 0.0 ? static_cast<dds_duration_t>(std::llround(seconds * 1e9)) : DDS_INFINITY;
}
}  // namespace

std::string topic_name(std::string_view prefix, const TopicQos& qos) {
  std::string name(prefix);
  name += '/';
  name += qos.suffix;
  return name;
}

QosPtr make_qos(const TopicQos& qos) {
  QosPtr q(dds_create_qos());
  dds_qset_reliability(
      q.get(),
      qos.reliability == Reliability::kReliable ? DDS_RELIABILITY_RELIABLE : DDS_RELIABILITY_BEST_EFFORT,
      DDS_MSECS(100));
  dds_qset_durability(q.get(), qos.durability == Durability::kTransientLocal ? DDS_DURABILITY_TRANSIENT_LOCAL
                                                                             : DDS_DURABILITY_VOLATILE);
  dds_qset_history(q.get(), DDS_HISTORY_KEEP_LAST, qos.history_depth);
  // What a transient-local writer keeps for late joiners is the durability
  // service's history (Cyclone's default: the last sample only), not the
  // history above: without this a late reader got one reply, not 16.
  if (qos.durability == Durability::kTransientLocal) {
    dds_qset_durability_service(q.get(), 0, DDS_HISTORY_KEEP_LAST, qos.history_depth, DDS_LENGTH_UNLIMITED,
                                DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED);
  }
  if (qos.deadline_s > 0.0) dds_qset_deadline(q.get(), to_duration(qos.deadline_s));
  if (qos.liveliness_lease_s > 0.0) {
    dds_qset_liveliness(q.get(), DDS_LIVELINESS_AUTOMATIC, to_duration(qos.liveliness_lease_s));
  }
  return q;
}

}  // namespace softgrasp::dds
