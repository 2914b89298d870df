#pragma once
// Typed DDS writer and reader of one softgrasp topic (topic_traits.hpp).
//
//   Writer<TissueStateTopic> w(participant, "softgrasp");
//   w.write(state);                       // no allocation by us
//   Reader<TissueStateTopic> r(participant, "softgrasp");
//   if (r.wait(100ms)) while (r.take(sample)) ...
//
// Setup (constructors) throws DdsError naming the topic; write/take report
// failures as values (the publisher and command threads count them).
// QoS: the topic's row of kTopicTable unless the caller passes another
// (tests shorten deadlines; the bridge takes the state deadline from config).
// The override applies to the reader/writer only: the topic entity always
// carries the table's QoS, since Cyclone requires one topic QoS per name
// and participant.

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

#include "softgrasp/dds/entity.hpp"
#include "softgrasp/dds/errors.hpp"
#include "softgrasp/dds/participant.hpp"
#include "softgrasp/dds/topic_traits.hpp"

namespace softgrasp::dds {

namespace detail {
/// Creates the topic entity; throws DdsError naming it.
Entity create_topic(const Participant& participant, const dds_topic_descriptor_t* descriptor,
                    const std::string& name, const TopicQos& qos);
Entity create_writer(const Participant& participant, const Entity& topic, const std::string& name,
                     const TopicQos& qos);
Entity create_reader(const Participant& participant, const Entity& topic, const std::string& name,
                     const TopicQos& qos);
/// Polls `matched()` every millisecond until it is >= n or the timeout passes.
bool wait_matched(dds_entity_t entity, bool writer, std::uint32_t n, std::chrono::nanoseconds timeout);
}  // namespace detail

template <class Topic>
class Writer {
 public:
  Writer(const Participant& participant, std::string_view prefix, const TopicQos& qos = topic_qos(Topic::kId))
      : name_(topic_name(prefix, qos)),
        qos_(qos),
        topic_(detail::create_topic(participant, Topic::descriptor(), name_, topic_qos(Topic::kId))),
        writer_(detail::create_writer(participant, topic_, name_, qos)),
        wire_(std::make_unique<typename Topic::Wire>()) {}
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  /// Converts and writes. DDS_RETCODE_OK, or Cyclone's error code; a
  /// sample over the bounds is clamped and counted in clamped().
  dds_return_t write(const typename Topic::Sample& sample) noexcept {
    if (!to_wire(sample, *wire_)) ++clamped_;
    return dds_write(writer_.get(), &wire_->sample);
  }
  /// Writes a ready C sample (the benchmark's echo path).
  dds_return_t write_c(const typename Topic::CSample& sample) noexcept {
    return dds_write(writer_.get(), &sample);
  }

  /// Matched readers now.
  [[nodiscard]] std::uint32_t matched() const noexcept {
    dds_publication_matched_status_t s{};
    return dds_get_publication_matched_status(writer_.get(), &s) == DDS_RETCODE_OK ? s.current_count : 0;
  }
  /// Waits (polling, setup/tests only) until at least n readers matched.
  bool wait_for_readers(std::uint32_t n, std::chrono::nanoseconds timeout) const {
    return detail::wait_matched(writer_.get(), true, n, timeout);
  }
  /// Reliable topics: waits until every matched reader acknowledged what
  /// was written (the CLI before it exits). False on timeout.
  bool wait_for_acks(std::chrono::nanoseconds timeout) const noexcept {
    return dds_wait_for_acks(writer_.get(), static_cast<dds_duration_t>(std::max<std::int64_t>(
                                                timeout.count(), 0))) == DDS_RETCODE_OK;
  }
  [[nodiscard]] std::uint64_t clamped() const noexcept { return clamped_; }
  [[nodiscard]] const std::string& name() const noexcept { return name_; }
  [[nodiscard]] const TopicQos& qos() const noexcept { return qos_; }
  [[nodiscard]] dds_entity_t handle() const noexcept { return writer_.get(); }

 private:
  std::string name_;
  TopicQos qos_;
  Entity topic_;
  Entity writer_;
  std::unique_ptr<typename Topic::Wire> wire_;
  std::uint64_t clamped_ = 0;
};

enum class TakeResult : std::uint8_t {
  kSample,  ///< `out` holds a sample (check truncated() for bound cuts)
  kNone,    ///< nothing to take
  kNoData,  ///< an instance state change without data (dispose, not-alive)
  kError,   ///< dds_take failed
};

template <class Topic>
class Reader {
 public:
  Reader(const Participant& participant, std::string_view prefix, const TopicQos& qos = topic_qos(Topic::kId))
      : name_(topic_name(prefix, qos)),
        qos_(qos),
        topic_(detail::create_topic(participant, Topic::descriptor(), name_, topic_qos(Topic::kId))),
        reader_(detail::create_reader(participant, topic_, name_, qos)),
        waitset_(check(dds_create_waitset(participant.handle()), "dds_create_waitset", name_)),
        condition_(check(dds_create_readcondition(reader_.get(), DDS_ANY_STATE), "dds_create_readcondition",
                         name_)) {
    check(dds_waitset_attach(waitset_.get(), condition_.get(), 0), "dds_waitset_attach", name_);
  }
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;
  ~Reader() {
    // The condition must leave the waitset before either is deleted.
    (void)dds_waitset_detach(waitset_.get(), condition_.get());
  }

  /// Takes the oldest sample, converting it into `out` (Cyclone loans the
  /// buffer; no allocation by us).
  TakeResult take(typename Topic::Sample& out) noexcept {
    void* samples[1] = {nullptr};
    dds_sample_info_t info{};
    const dds_return_t n = dds_take(reader_.get(), samples, &info, 1, 1);
    if (n < 0) return TakeResult::kError;
    if (n == 0) return TakeResult::kNone;
    TakeResult result = TakeResult::kNoData;
    if (info.valid_data) {
      if (!from_wire(*static_cast<const typename Topic::CSample*>(samples[0]), out)) ++truncated_;
      last_source_timestamp_ = info.source_timestamp;
      result = TakeResult::kSample;
    }
    (void)dds_return_loan(reader_.get(), samples, n);
    return result;
  }
  /// Takes and hands the C sample to `fn` without converting (benchmark echo).
  template <class Fn>
  TakeResult take_c(Fn&& fn) noexcept {
    void* samples[1] = {nullptr};
    dds_sample_info_t info{};
    const dds_return_t n = dds_take(reader_.get(), samples, &info, 1, 1);
    if (n < 0) return TakeResult::kError;
    if (n == 0) return TakeResult::kNone;
    const TakeResult result = info.valid_data ? TakeResult::kSample : TakeResult::kNoData;
    if (info.valid_data) fn(*static_cast<const typename Topic::CSample*>(samples[0]));
    (void)dds_return_loan(reader_.get(), samples, n);
    return result;
  }
  /// Blocks until a sample (or state change) is there or the timeout passes.
  bool wait(std::chrono::nanoseconds timeout) noexcept {
    return dds_waitset_wait(waitset_.get(), nullptr, 0, static_cast<dds_duration_t>(timeout.count())) > 0;
  }
  /// Waits up to `timeout` for one sample; kNone on timeout.
  TakeResult take_within(typename Topic::Sample& out, std::chrono::nanoseconds timeout) noexcept {
    const auto until = std::chrono::steady_clock::now() + timeout;
    for (;;) {
      const TakeResult r = take(out);
      if (r == TakeResult::kSample || r == TakeResult::kError) return r;
      const auto left = until - std::chrono::steady_clock::now();
      if (left <= std::chrono::nanoseconds::zero()) return TakeResult::kNone;
      (void)wait(left);
    }
  }

  [[nodiscard]] std::uint32_t matched() const noexcept {
    dds_subscription_matched_status_t s{};
    return dds_get_subscription_matched_status(reader_.get(), &s) == DDS_RETCODE_OK ? s.current_count : 0;
  }
  bool wait_for_writers(std::uint32_t n, std::chrono::nanoseconds timeout) const {
    return detail::wait_matched(reader_.get(), false, n, timeout);
  }
  /// Total requested-deadline-missed events on this reader (0 without a deadline).
  [[nodiscard]] std::uint32_t deadline_missed_total() const noexcept {
    dds_requested_deadline_missed_status_t s{};
    return dds_get_requested_deadline_missed_status(reader_.get(), &s) == DDS_RETCODE_OK ? s.total_count : 0;
  }
  /// Writers currently alive (liveliness) for this reader.
  [[nodiscard]] std::uint32_t alive_writers() const noexcept {
    dds_liveliness_changed_status_t s{};
    return dds_get_liveliness_changed_status(reader_.get(), &s) == DDS_RETCODE_OK ? s.alive_count : 0;
  }
  [[nodiscard]] std::uint64_t truncated() const noexcept { return truncated_; }
  /// Source timestamp of the last taken sample (the writer's wall clock) [ns].
  [[nodiscard]] dds_time_t last_source_timestamp() const noexcept { return last_source_timestamp_; }
  [[nodiscard]] const std::string& name() const noexcept { return name_; }
  [[nodiscard]] dds_entity_t handle() const noexcept { return reader_.get(); }
  [[nodiscard]] dds_entity_t read_condition() const noexcept { return condition_.get(); }

 private:
  std::string name_;
  TopicQos qos_;
  Entity topic_;
  Entity reader_;
  Entity waitset_;
  Entity condition_;
  std::uint64_t truncated_ = 0;
  dds_time_t last_source_timestamp_ = 0;
};

}  // namespace softgrasp::dds
