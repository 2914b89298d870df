#include "softgrasp/dds/endpoint.hpp"

#include <thread>

namespace softgrasp::dds::detail {

Entity create_topic(const Participant& participant, const dds_topic_descriptor_t* descriptor,
                    const std::string& name, const TopicQos& qos) {
  const QosPtr q = make_qos(qos);
  return Entity(check(dds_create_topic(participant.handle(), descriptor, name.c_str(), q.get(), nullptr),
                      "dds_create_topic", "topic " + name));
}

Entity create_writer(const Participant& participant, const Entity& topic, const std::string& name,
                     const TopicQos& qos) {
  const QosPtr q = make_qos(qos);
  return Entity(check(dds_create_writer(participant.handle(), topic.get(), q.get(), nullptr),
                      "dds_create_writer", "topic " + name));
}

Entity create_reader(const Participant& participant, const Entity& topic, const std::string& name,
                     const TopicQos& qos) {
  const QosPtr q = make_qos(qos);
  return Entity(check(dds_create_reader(participant.handle(), topic.get(), q.get(), nullptr),
                      "dds_create_reader", "topic " + name));
}

bool wait_matched(dds_entity_t entity, bool writer, std::uint32_t n, std::chrono::nanoseconds timeout) {
  const auto until = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    std::uint32_t current = 0;
    if (writer) {
      dds_publication_matched_status_t s{};
      if (dds_get_publication_matched_status(entity, &s) == DDS_RETCODE_OK) current = s.current_count;
    } else {
      dds_subscription_matched_status_t s{};
      if (dds_get_subscription_matched_status(entity, &s) == DDS_RETCODE_OK) current = s.current_count;
    }
    if (current >= n) return true;
    if (std::chrono::steady_clock::now() >= until) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
}

}  // namespace softgrasp::dds::detail
